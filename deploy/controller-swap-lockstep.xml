<?xml version="1.0"?>
<!-- Controller swap: scenario wrist-shuttle (deploy/scenarios/wrist-shuttle.xml, back and forth
     through the wrist singularity) with three switchable controllers in switch group
     'controllers': paper (law paper), dls (law dls), reduced_null (law reduced-null); paper starts active, the others
     are loaded, configured and inactive. Switch while it runs with singularis switch,
     naming the controller to activate (docs/switching.md). The deployment is
     the whole graph in one process;
     lockstep at 1 kHz: the plant publishes the state of cycle 0 when activated and the state of
     cycle k + 1 when the command of cycle k arrives; every other component runs when its inputs
     for a cycle are complete (tests/switch switches it 1,000 times while it runs).
     Written by tools/make_deployments.py. -->
<deployment name="controller-swap-lockstep" domain="0" time_mode="lockstep" match_timeout="10">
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
  <process name="main" participant_profile="singularis_participant" executor="shared">
    <component type="ode_plant" name="plant">
      <trigger inputs="cmd"/>
      <input port="cmd" topic="torque" qos="lockstep_command"/>
      <input port="ref" topic="task_reference" qos="lockstep"/>
      <output port="state" topic="joint_state" qos="lockstep"/>
      <output port="truth" topic="joint_state_truth" qos="lockstep"/>
      <output port="audit" topic="command_audit" qos="lockstep"/>
    </component>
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
    <component type="trajectory" name="trajectory">
      <trigger inputs="model regions"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <input port="regions" topic="region_state" qos="lockstep"/>
      <input port="command" topic="torque" qos="lockstep_command"/>
      <output port="ref" topic="task_reference" qos="lockstep"/>
    </component>
    <component type="osc_controller" name="paper" group="controllers">
      <trigger inputs="model regions ref state"/>
      <param name="law" value="paper"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <input port="regions" topic="region_state" qos="lockstep"/>
      <input port="ref" topic="task_reference" qos="lockstep"/>
      <input port="state" topic="joint_state" qos="lockstep"/>
      <output port="cmd" topic="torque" qos="lockstep_command"/>
    </component>
    <component type="osc_controller" name="dls" group="controllers" state="inactive">
      <trigger inputs="model regions ref state"/>
      <param name="law" value="dls"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <input port="regions" topic="region_state" qos="lockstep"/>
      <input port="ref" topic="task_reference" qos="lockstep"/>
      <input port="state" topic="joint_state" qos="lockstep"/>
      <output port="cmd" topic="torque" qos="lockstep_command"/>
    </component>
    <component type="osc_controller" name="reduced_null" group="controllers" state="inactive">
      <trigger inputs="model regions ref state"/>
      <param name="law" value="reduced-null"/>
      <param name="transfer_time" value="0.3"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <input port="regions" topic="region_state" qos="lockstep"/>
      <input port="ref" topic="task_reference" qos="lockstep"/>
      <input port="state" topic="joint_state" qos="lockstep"/>
      <output port="cmd" topic="torque" qos="lockstep_command"/>
    </component>
    <component type="metrics" name="metrics">
      <trigger inputs="truth cmd ref regions audit"/>
      <input port="truth" topic="joint_state_truth" qos="lockstep_observer"/>
      <input port="cmd" topic="torque" qos="lockstep_observer"/>
      <input port="ref" topic="task_reference" qos="lockstep_observer"/>
      <input port="regions" topic="region_state" qos="lockstep_observer"/>
      <input port="audit" topic="command_audit" qos="lockstep_observer"/>
      <input port="switches" topic="singularis/switch/reply" qos="event"/>
    </component>
  </process>
</deployment>
