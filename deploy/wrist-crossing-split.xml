<?xml version="1.0"?>
<!-- Scenario wrist-crossing (deploy/scenarios/wrist-crossing.xml) with the paper's controller,
     split over three processes (plant; kinematics and detector; controller, trajectory and
     metrics), which exchange samples through shared memory (data-sharing) on one host, or UDP
     when the processes are started on different hosts one by one (deploy option process);
     lockstep at 1 kHz: the plant publishes the state of cycle 0 when activated and the state of
     cycle k + 1 when the command of cycle k arrives; every other component runs when its inputs
     for a cycle are complete. Computes the same cycles as singularis sim with scenario wrist-crossing
     and controller paper (tests/robot checks that the metrics JSON is identical).
     Written by tools/make_deployments.py. -->
<deployment name="wrist-crossing-split" domain="0" time_mode="lockstep" match_timeout="10">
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
  <process name="plant" participant_profile="singularis_participant" executor="shared">
    <component type="ode_plant" name="plant">
      <trigger inputs="cmd"/>
      <input port="cmd" topic="torque" qos="lockstep_command"/>
      <input port="ref" topic="task_reference" qos="lockstep"/>
      <output port="state" topic="joint_state" qos="lockstep"/>
      <output port="truth" topic="joint_state_truth" qos="lockstep"/>
      <output port="audit" topic="command_audit" qos="lockstep"/>
    </component>
  </process>
  <process name="estimation" participant_profile="singularis_participant" executor="shared">
    <component type="kinematics" name="kinematics">
      <trigger inputs="state"/>
      <input port="state" topic="joint_state" qos="lockstep"/>
      <output port="model" topic="model_state" qos="lockstep"/>
    </component>
    <component type="region_detector" name="regions">
      <trigger inputs="model"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <output port="regions" topic="region_state" qos="lockstep"/>
    </component>
  </process>
  <process name="control" participant_profile="singularis_participant" executor="shared">
    <component type="trajectory" name="trajectory">
      <trigger inputs="model regions"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <input port="regions" topic="region_state" qos="lockstep"/>
      <input port="command" topic="torque" qos="lockstep_command"/>
      <output port="ref" topic="task_reference" qos="lockstep"/>
    </component>
    <component type="osc_controller" name="controller">
      <trigger inputs="model regions ref"/>
      <param name="law" value="paper"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <input port="regions" topic="region_state" qos="lockstep"/>
      <input port="ref" topic="task_reference" qos="lockstep"/>
      <output port="cmd" topic="torque" qos="lockstep_command"/>
    </component>
    <component type="metrics" name="metrics">
      <trigger inputs="truth cmd ref regions audit"/>
      <input port="truth" topic="joint_state_truth" qos="lockstep_observer"/>
      <input port="cmd" topic="torque" qos="lockstep_observer"/>
      <input port="ref" topic="task_reference" qos="lockstep_observer"/>
      <input port="regions" topic="region_state" qos="lockstep_observer"/>
      <input port="audit" topic="command_audit" qos="lockstep_observer"/>
    </component>
  </process>
</deployment>
