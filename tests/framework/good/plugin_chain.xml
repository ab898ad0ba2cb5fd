<?xml version="1.0"?>
<!-- Components from a plugin built in the test tree, found by library name on the plugin path. -->
<deployment name="plugin-chain" domain="90" time_mode="realtime">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <process name="main" participant_profile="singularis_participant">
    <component type="toy_counter" name="counter">
      <trigger period="0.002"/>
      <param name="dof" value="3"/>
      <param name="step" value="0.5"/>
      <param name="stop_after" value="100000"/>
      <output port="out" topic="state" qos="lockstep"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <param name="gain" value="-3"/>
      <param name="mode" value="negate"/>
      <input port="in" topic="state" qos="lockstep"/>
      <output port="out" topic="cmd" qos="lockstep"/>
    </component>
    <component type="test_sink" name="sink">
      <trigger inputs="in"/>
      <param name="expect" value="60"/>
      <input port="in" topic="cmd" qos="lockstep"/>
    </component>
  </process>
</deployment>
