<?xml version="1.0"?>
<!-- QoS profiles that no profile file defines. -->
<!-- expect: missing_qos_profile.xml:12:21: error: QoS profile 'fast_participant' not found among the participant profiles of ../../../deploy/profiles/singularis-qos.xml, ../profiles/test-qos.xml; participant profiles: singularis_participant -->
<!-- expect: missing_qos_profile.xml:15:40: error: component 'counter' port 'out': QoS profile 'rt_stat' not found among the data_writer profiles of ../../../deploy/profiles/singularis-qos.xml, ../profiles/test-qos.xml; data_writer profiles:... -->
<!-- expect: missing_qos_profile.xml:20:36: error: component 'logger' port 'in': QoS profile 'only_writer' not found among the data_reader profiles of ../../../deploy/profiles/singularis-qos.xml, ../profiles/test-qos.xml (there is a... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/test-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p" participant_profile="fast_participant">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_stat"/>
    </component>
    <component type="toy_logger" name="logger">
      <trigger inputs="in"/>
      <param name="tag" value="x"/>
      <input port="in" topic="cmd" qos="only_writer"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
