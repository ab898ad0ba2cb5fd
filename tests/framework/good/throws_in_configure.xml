<?xml version="1.0"?>
<!-- Valid, but the component throws in configure: the runtime must stop cleanly and say which. -->
<deployment name="throws" domain="90" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <process name="main">
    <component type="test_thrower" name="broken">
      <trigger period="0.01"/>
      <param name="where" value="configure"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
