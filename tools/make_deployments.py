#!/usr/bin/env python3
"""Writes the shipped deployments of every scenario (deploy/<scenario>.xml, one process, and
deploy/<scenario>-split.xml, three processes), the realtime wrist crossing, and the controller
swap (deploy/controller-swap.xml, realtime over three processes, and -lockstep.xml, one process:
three switchable controllers), so that they stay one design: change the graph here and run
`python3 tools/make_deployments.py`.

The graph (what `singularis sim` computes in one loop):
  plant --joint_state--> kinematics --model_state--> regions --region_state--> trajectory, controller
  trajectory --task_reference--> controller --torque--> plant
  plant --joint_state_truth, command_audit--> metrics <-- torque, task_reference, region_state (observer)
  controller --torque--> trajectory (the active controller's law decides the exit re-planning)
  trajectory --task_reference--> plant (its safety monitor's tracking-error check, docs/plant.md)
The scenario is named once, as a deployment parameter: every component takes the robot, the
controlled point, the region thresholds and the plant settings from it.
The controller swap has three controllers in one switch group on the torque topic (one active),
each also reading joint_state (the torque the plant applied, for a bumpless take-over), and its
metrics component reads the switch replies.
"""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ["wrist-crossing", "elbow-retraction", "shoulder-crossing", "wrist-hold", "boundary-graze",
             "ur5e-wrist-crossing"]
LAW = "paper"
# The controller swap: (instance name, law), the first one active.
SWAP_CONTROLLERS = [("paper", "paper"), ("dls", "dls"), ("reduced_null", "reduced-null")]
SWAP_SCENARIO = "wrist-shuttle"
# Realtime: every process runs SCHED_FIFO at this priority with its memory locked (every thread of
# it, the middleware's too: the framework applies it before the process's DDS participant exists),
# and the run states what it tolerates of the plant's counters (the plant holds the arm after
# command_timeout without a command). Measured on a loaded 2-core machine (docs/realtime.md).
RT_SCHEDULING = '<scheduling policy="fifo" priority="80"{cpus} lock_memory="true"/>'
# No CPU affinity: pinning the plant to CPU 1 and the others to CPU 0 halved the steps without a
# fresh command on the 2-core VM, but a Fast DDS data-sharing listener that spins (after a foreign
# writer: issue 13) then starves every FIFO thread of the same priority pinned to its CPU, and
# estimation and control no longer stopped (killed after 10 s of SIGTERM in switch.cli).
RT_SPLIT_CPUS = {}
# Realtime with more than one process: the heartbeats and their reception run at FIFO 80 with the
# loop, above any normal-priority work, so a lease of 50 cycles of a 1 kHz loop holds on a loaded
# machine: a dead, stopped or unreachable process is declared within 50-60 ms
# (bench/faults/detection.py --scheduled). The framework's default (0.25 s) is for deployments
# under the normal scheduler.
RT_LEASE = "0.05"
RT_BUDGETS = [("commands_missing", "steps", "0.05"), ("hold_steps", "steps", "0.01"), ("longest_hold_steps", None, "50")]


def components(scenario, mode):
    lock = mode == "lockstep"
    st = "lockstep" if lock else "rt_state"
    cmd = "lockstep_command" if lock else "rt_command"
    obs = "lockstep_observer" if lock else "rt_observer"
    plant_trigger = '<trigger inputs="cmd"/>' if lock else '<trigger period="0.001"/>'
    plant_extra = "" if lock else '\n      <param name="command_timeout" value="0.005"/>'
    return {
        "plant": f"""    <component type="ode_plant" name="plant">
      {plant_trigger}{plant_extra}
      <input port="cmd" topic="torque" qos="{cmd}"/>
      <input port="ref" topic="task_reference" qos="{st}"/>
      <output port="state" topic="joint_state" qos="{st}"/>
      <output port="truth" topic="joint_state_truth" qos="{st}"/>
      <output port="audit" topic="command_audit" qos="{st}"/>
    </component>""",
        "kinematics": f"""    <component type="kinematics" name="kinematics">
      <trigger inputs="state"/>
      <input port="state" topic="joint_state" qos="{st}"/>
      <output port="model" topic="model_state" qos="{st}"/>
    </component>""",
        "regions": f"""    <component type="region_detector" name="regions">
      <trigger inputs="model"/>
      <input port="model" topic="model_state" qos="{st}"/>
      <output port="regions" topic="region_state" qos="{st}"/>
    </component>""",
        "trajectory": f"""    <component type="trajectory" name="trajectory">
      <trigger inputs="model regions"/>
      <input port="model" topic="model_state" qos="{st}"/>
      <input port="regions" topic="region_state" qos="{st}"/>
      <input port="command" topic="torque" qos="{cmd}"/>
      <output port="ref" topic="task_reference" qos="{st}"/>
    </component>""",
        "controller": f"""    <component type="osc_controller" name="controller">
      <trigger inputs="model regions ref"/>
      <param name="law" value="{LAW}"/>
      <input port="model" topic="model_state" qos="{st}"/>
      <input port="regions" topic="region_state" qos="{st}"/>
      <input port="ref" topic="task_reference" qos="{st}"/>
      <output port="cmd" topic="torque" qos="{cmd}"/>
    </component>""",
        "metrics": f"""    <component type="metrics" name="metrics">
      <trigger inputs="truth cmd ref regions audit"/>
      <input port="truth" topic="joint_state_truth" qos="{obs}"/>
      <input port="cmd" topic="torque" qos="{obs}"/>
      <input port="ref" topic="task_reference" qos="{obs}"/>
      <input port="regions" topic="region_state" qos="{obs}"/>
      <input port="audit" topic="command_audit" qos="{obs}"/>
    </component>""",
    }


def swap_controllers(mode):
    """The three switchable controllers of the controller swap (one switch group, the first active)."""
    lock = mode == "lockstep"
    st = "lockstep" if lock else "rt_state"
    cmd = "lockstep_command" if lock else "rt_command"
    out = []
    for i, (name, law) in enumerate(SWAP_CONTROLLERS):
        state = "" if i == 0 else ' state="inactive"'
        out.append(f"""    <component type="osc_controller" name="{name}" group="controllers"{state}>
      <trigger inputs="model regions ref state"/>
      <param name="law" value="{law}"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="{st}"/>
      <input port="regions" topic="region_state" qos="{st}"/>
      <input port="ref" topic="task_reference" qos="{st}"/>
      <input port="state" topic="joint_state" qos="{st}"/>
      <output port="cmd" topic="torque" qos="{cmd}"/>
    </component>""")
    return "\n".join(out)


def deployment(scenario, split, mode="lockstep", name=None, swap=False, secure=False):
    c = components(scenario, mode)
    if swap:
        c["controller"] = swap_controllers(mode)
        c["metrics"] = c["metrics"].replace(
            '<input port="audit" topic="command_audit" qos="%s"/>' % ("lockstep_observer" if mode == "lockstep"
                                                                       else "rt_observer"),
            '<input port="audit" topic="command_audit" qos="%s"/>\n'
            '      <input port="switches" topic="singularis/switch/reply" qos="event"/>'
            % ("lockstep_observer" if mode == "lockstep" else "rt_observer"))
    name = name or scenario + ("-split" if split else "") + ("" if mode == "lockstep" else "-realtime")
    if secure:
        name += "-secure"
    if split:
        groups = [("plant", ["plant"]), ("estimation", ["kinematics", "regions"]),
                  ("control", ["trajectory", "controller", "metrics"])]
    else:
        groups = [("main", ["plant", "kinematics", "regions", "trajectory", "controller", "metrics"])]
    if mode == "lockstep":
        what = ("lockstep at 1 kHz: the plant publishes the state of cycle 0 when activated and the state of\n"
                "     cycle k + 1 when the command of cycle k arrives; every other component runs when its inputs\n"
                "     for a cycle are complete. Computes the same cycles as singularis sim with scenario " + scenario +
                "\n     and controller " + LAW + " (tests/robot checks that the metrics JSON is identical).")
    else:
        what = ("realtime at 1 kHz: the plant steps on the wall clock every 1 ms (absolute deadlines) with the\n"
                "     newest command; a command that is late or missing is counted, and after 5 ms without one the\n"
                "     plant holds. The other components run as soon as their inputs for a cycle are complete.")
    if swap and mode == "lockstep":
        what = ("lockstep at 1 kHz: the plant publishes the state of cycle 0 when activated and the state of\n"
                "     cycle k + 1 when the command of cycle k arrives; every other component runs when its inputs\n"
                "     for a cycle are complete (tests/switch switches it 1,000 times while it runs).")
    where = ("split over three processes (plant; kinematics and detector; controller, trajectory and\n"
             "     metrics), which exchange samples through shared memory (data-sharing) on one host, or UDP\n"
             "     when the processes are started on different hosts one by one (deploy option process)"
             if split else "the whole graph in one process")
    profiles = '  <profiles file="profiles/singularis-qos.xml"/>\n'
    swap_topics = '\n  <topic name="singularis/switch/reply" type="SwitchReply" external="true"/>' if swap else ""
    if mode != "lockstep" and not split:
        profiles = '  <profiles file="profiles/no-intraprocess.xml"/>\n' + profiles
    if swap:
        names = ", ".join("%s (law %s)" % (n, l) for n, l in SWAP_CONTROLLERS)
        header = (f"Controller swap: scenario {scenario} (deploy/scenarios/{scenario}.xml, back and forth\n"
                  f"     through the wrist singularity) with three switchable controllers in switch group\n"
                  f"     'controllers': {names}; {SWAP_CONTROLLERS[0][0]} starts active, the others\n"
                  f"     are loaded, configured and inactive. Switch while it runs with singularis switch,\n"
                  f"     naming the controller to activate (docs/switching.md). The deployment is\n"
                  f"     {where};\n     {what}")
    else:
        header = (f"Scenario {scenario} (deploy/scenarios/{scenario}.xml) with the paper's controller,\n"
                  f"     {where};\n     {what}")
    if secure:
        header += ("\n     The secure twin: DDS Security (authentication, access control, encryption) for every\n"
                   "     participant, with the keystore deploy/keystores/" + name + ", made once by\n"
                   "     singularis security init deploy/" + name + ".xml (docs/security.md).")
    # Who may operate the controller swap (singularis switch joins as 'singularis/operator'); nobody
    # else is answered (components/framework/README.md, "Who may operate"; docs/security.md).
    operator = ("  <!-- singularis switch (switching and loading controllers): the only client outside the\n"
                "       deployment that it answers (without <security> a name can be forged: docs/security.md). -->\n"
                '  <operator participant="singularis/operator" load="true"/>\n') if swap else ""
    out = [f"""<?xml version="1.0"?>
<!-- {header}
     Written by tools/make_deployments.py. -->
<deployment name="{name}" domain="0" time_mode="{mode}" match_timeout="10">
{profiles}  <plugin library="singularis_components"/>
  <!-- The scenario names the robot, its start, the controlled point, the moves and the plant and
       sensor settings, once for every component. -->
  <param name="scenario" value="scenarios/{scenario}.xml"/>
  <topic name="joint_state" type="JointState"/>
  <topic name="joint_state_truth" type="JointState"/>
  <topic name="model_state" type="ModelState"/>
  <topic name="region_state" type="RegionState"/>
  <topic name="task_reference" type="TaskReference"/>
  <topic name="torque" type="JointTorqueCommand" command="true"/>
  <topic name="command_audit" type="CommandAudit"/>{swap_topics}
{operator}  <status topic="singularis/status" period="1.0" qos="status"/>"""]
    if mode != "lockstep" and split:
        out.append("  <!-- A process not heard from for this long is declared failed (at FIFO 80: see the\n"
                   "       liveliness section of docs/realtime.md). -->")
        out.append(f'  <liveliness lease="{RT_LEASE}"/>')
    if secure:
        out.append(f'  <security keystore="keystores/{name}"/>')
    if mode != "lockstep":
        out.append("  <!-- Overload is not silent: a run over one of these budgets exits with status 3. -->")
        for counter, per, limit in RT_BUDGETS:
            per_attr = f' per="{per}"' if per else ""
            out.append(f'  <budget component="plant" counter="{counter}"{per_attr} max="{limit}"/>')
    for pname, comps in groups:
        out.append(f'  <process name="{pname}" participant_profile="singularis_participant" executor="shared">')
        if mode != "lockstep":
            cpus = ' cpus="%s"' % RT_SPLIT_CPUS[pname] if split and pname in RT_SPLIT_CPUS else ""
            out.append("    " + RT_SCHEDULING.format(cpus=cpus))
        out.extend(c[x] for x in comps)
        out.append("  </process>")
    out.append("</deployment>\n")
    return "\n".join(out)


def main():
    written = []
    for sc in SCENARIOS:
        for split in (False, True):
            path = os.path.join(ROOT, "deploy", sc + ("-split" if split else "") + ".xml")
            with open(path, "w") as f:
                f.write(deployment(sc, split))
            written.append(path)
    for split in (False, True):
        path = os.path.join(ROOT, "deploy", "wrist-crossing-realtime" + ("-split" if split else "") + ".xml")
        with open(path, "w") as f:
            f.write(deployment("wrist-crossing", split, mode="realtime"))
        written.append(path)
    for mode, split, suffix in (("realtime", True, ""), ("lockstep", False, "-lockstep")):
        path = os.path.join(ROOT, "deploy", "controller-swap" + suffix + ".xml")
        with open(path, "w") as f:
            f.write(deployment(SWAP_SCENARIO, split, mode=mode, name="controller-swap" + suffix, swap=True))
        written.append(path)
    # The secure twins of the realtime split deployment and of the controller swap.
    path = os.path.join(ROOT, "deploy", "wrist-crossing-realtime-split-secure.xml")
    with open(path, "w") as f:
        f.write(deployment("wrist-crossing", True, mode="realtime", secure=True))
    written.append(path)
    path = os.path.join(ROOT, "deploy", "controller-swap-secure.xml")
    with open(path, "w") as f:
        f.write(deployment(SWAP_SCENARIO, True, mode="realtime", name="controller-swap", swap=True, secure=True))
    written.append(path)
    for p in written:
        print(os.path.relpath(p, ROOT))
    return 0


if __name__ == "__main__":
    sys.exit(main())
