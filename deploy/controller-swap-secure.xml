<?xml version="1.0"?>
<!-- Controller swap: scenario wrist-shuttle (deploy/scenarios/wrist-shuttle.xml, back and forth
     through the wrist singularity) with three switchable controllers in switch group
     'controllers': paper (law paper), dls (law dls), reduced_null (law reduced-null); paper starts active, the others
     are loaded, configured and inactive. Switch while it runs with singularis switch,
     naming the controller to activate (docs/switching.md). The deployment is
     split over three processes (plant; kinematics and detector; controller, trajectory and
     metrics), which exchange samples through shared memory (data-sharing) on one host, or UDP
     when the processes are started on different hosts one by one (deploy option process);
     realtime at 1 kHz: the plant steps on the wall clock every 1 ms (absolute deadlines) with the
     newest command; a command that is late or missing is counted, and after 5 ms without one the
     plant holds. The other components run as soon as their inputs for a cycle are complete.
     The secure twin: DDS Security (authentication, access control, encryption) for every
     participant, with the keystore deploy/keystores/controller-swap-secure, made once by
     singularis security init deploy/controller-swap-secure.xml (docs/security.md).
     Written by tools/make_deployments.py. -->
<deployment name="controller-swap-secure" domain="0" time_mode="realtime" match_timeout="10">
  <profiles file="profiles/singularis-qos.xml"/>
  <plugin library="singularis_components"/>
  <!-- The scenario names the robot, its start, the controlled point, the moves and the plant and
       sensor settings, once for every component. -->
  <param name="scenario" value="scenarios/wrist-shuttle.xml"/>
  <topic name="joint_state" type="JointState"/>
  <topic name="joint_state_truth" type="JointState"/>
  <topic name="model_state" type="ModelState"/>
  <topic name="region_state" type="RegionState"/>
  <topic name="task_reference" type="TaskReference"/>
  <topic name="torque" type="JointTorqueCommand" command="true"/>
  <topic name="command_audit" type="CommandAudit"/>
  <topic name="singularis/switch/reply" type="SwitchReply" external="true"/>
  <!-- singularis switch (switching and loading controllers): the only client outside the
       deployment that it answers (without <security> a name can be forged: docs/security.md). -->
  <operator participant="singularis/operator" load="true"/>
  <status topic="singularis/status" period="1.0" qos="status"/>
  <!-- A process not heard from for this long is declared failed (at FIFO 80: see the
       liveliness section of docs/realtime.md). -->
  <liveliness lease="0.05"/>
  <security keystore="keystores/controller-swap-secure"/>
  <!-- Overload is not silent: a run over one of these budgets exits with status 3. -->
  <budget component="plant" counter="commands_missing" per="steps" max="0.05"/>
  <budget component="plant" counter="hold_steps" per="steps" max="0.01"/>
  <budget component="plant" counter="longest_hold_steps" max="50"/>
  <process name="plant" participant_profile="singularis_participant" executor="shared">
    <scheduling policy="fifo" priority="80" lock_memory="true"/>
    <component type="ode_plant" name="plant">
      <trigger period="0.001"/>
      <param name="command_timeout" value="0.005"/>
      <input port="cmd" topic="torque" qos="rt_command"/>
      <input port="ref" topic="task_reference" qos="rt_state"/>
      <output port="state" topic="joint_state" qos="rt_state"/>
      <output port="truth" topic="joint_state_truth" qos="rt_state"/>
      <output port="audit" topic="command_audit" qos="rt_state"/>
    </component>
  </process>
  <process name="estimation" participant_profile="singularis_participant" executor="shared">
    <scheduling policy="fifo" priority="80" lock_memory="true"/>
    <component type="kinematics" name="kinematics">
      <trigger inputs="state"/>
      <input port="state" topic="joint_state" qos="rt_state"/>
      <output port="model" topic="model_state" qos="rt_state"/>
    </component>
    <component type="region_detector" name="regions">
      <trigger inputs="model"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <output port="regions" topic="region_state" qos="rt_state"/>
    </component>
  </process>
  <process name="control" participant_profile="singularis_participant" executor="shared">
    <scheduling policy="fifo" priority="80" lock_memory="true"/>
    <component type="trajectory" name="trajectory">
      <trigger inputs="model regions"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <input port="regions" topic="region_state" qos="rt_state"/>
      <input port="command" topic="torque" qos="rt_command"/>
      <output port="ref" topic="task_reference" qos="rt_state"/>
    </component>
    <component type="osc_controller" name="paper" group="controllers">
      <trigger inputs="model regions ref state"/>
      <param name="law" value="paper"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <input port="regions" topic="region_state" qos="rt_state"/>
      <input port="ref" topic="task_reference" qos="rt_state"/>
      <input port="state" topic="joint_state" qos="rt_state"/>
      <output port="cmd" topic="torque" qos="rt_command"/>
    </component>
    <component type="osc_controller" name="dls" group="controllers" state="inactive">
      <trigger inputs="model regions ref state"/>
      <param name="law" value="dls"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <input port="regions" topic="region_state" qos="rt_state"/>
      <input port="ref" topic="task_reference" qos="rt_state"/>
      <input port="state" topic="joint_state" qos="rt_state"/>
      <output port="cmd" topic="torque" qos="rt_command"/>
    </component>
    <component type="osc_controller" name="reduced_null" group="controllers" state="inactive">
      <trigger inputs="model regions ref state"/>
      <param name="law" value="reduced-null"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <input port="regions" topic="region_state" qos="rt_state"/>
      <input port="ref" topic="task_reference" qos="rt_state"/>
      <input port="state" topic="joint_state" qos="rt_state"/>
      <output port="cmd" topic="torque" qos="rt_command"/>
    </component>
    <component type="metrics" name="metrics">
      <trigger inputs="truth cmd ref regions audit"/>
      <input port="truth" topic="joint_state_truth" qos="rt_observer"/>
      <input port="cmd" topic="torque" qos="rt_observer"/>
      <input port="ref" topic="task_reference" qos="rt_observer"/>
      <input port="regions" topic="region_state" qos="rt_observer"/>
      <input port="audit" topic="command_audit" qos="rt_observer"/>
      <input port="switches" topic="singularis/switch/reply" qos="event"/>
    </component>
  </process>
</deployment>
