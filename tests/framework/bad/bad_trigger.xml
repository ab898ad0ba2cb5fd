<?xml version="1.0"?>
<!-- Triggers that name no input, an output, or give both a period and inputs. -->
<!-- expect: bad_trigger.xml:13:7: error: component 'counter': a trigger has either a period or inputs, not both -->
<!-- expect: bad_trigger.xml:17:7: error: component 'scale' port 'out': the trigger names an output; inputs of type 'toy_scale': in, goal -->
<!-- expect: bad_trigger.xml:17:7: error: component 'scale' port 'goal': trigger input is not bound to a topic: the component would never run -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01" inputs="out"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in out goal"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
