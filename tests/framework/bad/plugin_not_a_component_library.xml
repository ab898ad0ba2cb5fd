<?xml version="1.0"?>
<!-- A shared library that is not a component library. -->
<!-- expect: plugin_not_a_component_library.xml:7:11: error: plugin '...' is not a Singularis component library: it does not export singularis_plugin_abi_version (define its registration function with SINGULARIS_PLUGIN) -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <plugin library="singularis_test_notaplugin"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
