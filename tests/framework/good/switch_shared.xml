<?xml version="1.0"?>
<!-- switch.xml on the shared executor (a controller is loaded into it while it runs: test_switch.cpp).
     3,000,000 cycles: the lockstep loop runs as fast as the machine allows, and the test must be done
     switching before it finishes (300,000 were used up first on a loaded machine). -->
<deployment name="switch_shared" domain="90" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <topic name="ref" type="TaskReference"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <!-- The switch and load clients of test_switch.cpp (the framework's ServiceClient). -->
  <operator participant="singularis/operator" load="true"/>
  <process name="main" participant_profile="singularis_participant" executor="shared">
    <component type="test_plant" name="plant">
      <trigger inputs="cmd"/>
      <param name="cycles" value="3000000"/>
      <input port="cmd" topic="cmd" qos="lockstep_command"/>
      <output port="state" topic="state" qos="lockstep"/>
    </component>
    <component type="test_reference" name="reference">
      <trigger inputs="state"/>
      <input port="state" topic="state" qos="lockstep"/>
      <output port="ref" topic="ref" qos="lockstep"/>
    </component>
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
  </process>
</deployment>
