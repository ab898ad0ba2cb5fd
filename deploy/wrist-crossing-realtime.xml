<?xml version="1.0"?>
<!-- Scenario wrist-crossing (deploy/scenarios/wrist-crossing.xml) with the paper's controller,
     the whole graph in one process;
     realtime at 1 kHz: the plant steps on the wall clock every 1 ms (absolute deadlines) with the
     newest command; a command that is late or missing is counted, and after 5 ms without one the
     plant holds. The other components run as soon as their inputs for a cycle are complete.
     Written by tools/make_deployments.py. -->
<deployment name="wrist-crossing-realtime" domain="0" time_mode="realtime" match_timeout="10">
  <profiles file="profiles/no-intraprocess.xml"/>
  <profiles file="profiles/singularis-qos.xml"/>
  <plugin library="singularis_components"/>
  <!-- The scenario names the robot, its start, the controlled point, the moves and the plant and
       sensor settings, once for every component. -->
  <param name="scenario" value="scenarios/wrist-crossing.xml"/>
  <topic name="joint_state" type="JointState"/>
  <topic name="joint_state_truth" type="JointState"/>
  <topic name="model_state" type="ModelState"/>
  <topic name="region_state" type="RegionState"/>
  <topic name="task_reference" type="TaskReference"/>
  <topic name="torque" type="JointTorqueCommand" command="true"/>
  <topic name="command_audit" type="CommandAudit"/>
  <status topic="singularis/status" period="1.0" qos="status"/>
  <!-- Overload is not silent: a run over one of these budgets exits with status 3. -->
  <budget component="plant" counter="commands_missing" per="steps" max="0.05"/>
  <budget component="plant" counter="hold_steps" per="steps" max="0.01"/>
  <budget component="plant" counter="longest_hold_steps" max="50"/>
  <process name="main" participant_profile="singularis_participant" executor="shared">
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
    <component type="trajectory" name="trajectory">
      <trigger inputs="model regions"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <input port="regions" topic="region_state" qos="rt_state"/>
      <input port="command" topic="torque" qos="rt_command"/>
      <output port="ref" topic="task_reference" qos="rt_state"/>
    </component>
    <component type="osc_controller" name="controller">
      <trigger inputs="model regions ref"/>
      <param name="law" value="paper"/>
      <input port="model" topic="model_state" qos="rt_state"/>
      <input port="regions" topic="region_state" qos="rt_state"/>
      <input port="ref" topic="task_reference" qos="rt_state"/>
      <output port="cmd" topic="torque" qos="rt_command"/>
    </component>
    <component type="metrics" name="metrics">
      <trigger inputs="truth cmd ref regions audit"/>
      <input port="truth" topic="joint_state_truth" qos="rt_observer"/>
      <input port="cmd" topic="torque" qos="rt_observer"/>
      <input port="ref" topic="task_reference" qos="rt_observer"/>
      <input port="regions" topic="region_state" qos="rt_observer"/>
      <input port="audit" topic="command_audit" qos="rt_observer"/>
    </component>
  </process>
</deployment>
