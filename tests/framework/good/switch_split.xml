<?xml version="1.0"?>
<!-- switch3.xml over two processes: the plant and the reference in one, the three controllers of
     the switch group in the other. Three controllers of one switch group on the command topic: ctrl_a starts active; ctrl_b is
     inactive; ctrl_c is inactive and cannot be activated (its onActivate throws). -->
<deployment name="switch_split" domain="90" time_mode="lockstep" match_timeout="20">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <topic name="ref" type="TaskReference"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <!-- The switch and load clients of test_switch.cpp (the framework's ServiceClient). -->
  <operator participant="singularis/operator" load="true"/>
  <process name="plant_side" participant_profile="singularis_participant">
    <component type="test_plant" name="plant">
      <trigger inputs="cmd"/>
      <param name="cycles" value="300000"/>
      <input port="cmd" topic="cmd" qos="lockstep_command"/>
      <output port="state" topic="state" qos="lockstep"/>
    </component>
    <component type="test_reference" name="reference">
      <trigger inputs="state"/>
      <input port="state" topic="state" qos="lockstep"/>
      <output port="ref" topic="ref" qos="lockstep"/>
    </component>
  </process>
  <process name="control_side" participant_profile="singularis_participant">
    <component type="test_controller" name="ctrl_a" group="controllers">
      <trigger inputs="state ref"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref" qos="lockstep"/>
      <output port="cmd" topic="cmd" qos="lockstep_command"/>
    </component>
    <component type="test_controller" name="ctrl_b" group="controllers" state="inactive">
      <trigger inputs="state ref"/>
      <param name="kp" value="5"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref" qos="lockstep"/>
      <output port="cmd" topic="cmd" qos="lockstep_command"/>
    </component>
    <component type="test_controller" name="ctrl_c" group="controllers" state="inactive">
      <trigger inputs="state ref"/>
      <param name="fail_activate" value="true"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref" qos="lockstep"/>
      <output port="cmd" topic="cmd" qos="lockstep_command"/>
    </component>
  </process>
</deployment>
