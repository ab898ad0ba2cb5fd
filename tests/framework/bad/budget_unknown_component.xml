<?xml version="1.0"?>
<!-- A budget on a component the deployment does not have. -->
<!-- expect: budget_unknown_component.xml:9:3: error: budget on component 'plant', which the deployment does not have; its components: counter -->
<deployment domain="98" time_mode="realtime">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <status period="1" qos="status"/>
  <budget component="plant" counter="commands_missing" per="steps" max="0.02"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
