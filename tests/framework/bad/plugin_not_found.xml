<?xml version="1.0"?>
<!-- A plugin library that cannot be found (and so a type that is unknown). -->
<!-- expect: plugin_not_found.xml:7:11: error: plugin 'singularis_no_such_toys' not found; looked for: ..., ... (set SINGULARIS_PLUGIN_PATH, or name the .so by its path) -->
<!-- expect: plugin_not_found.xml:11:16: error: component 'counter': unknown component type 'toy_counter'; known types: test_controller, test_plant, test_reference, test_sink, test_source, test_thrower -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_no_such_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
