<?xml version="1.0"?>
<!-- Every wait is bounded (issue 22): a lease of 1e9 s (the start hung and ignored SIGTERM), a
     match timeout of 11 days and a stop timeout of a day are refused by the schema. -->
<!-- expect: unbounded_waits.xml:8:46: error: Element 'deployment', attribute 'match_timeout': [facet 'maxInclusive'] The value '1e6' is greater than the maximum value allowed ('600'). -->
<!-- expect: unbounded_waits.xml:8:66: error: Element 'deployment', attribute 'stop_timeout': [facet 'maxInclusive'] The value '86400' is greater than the maximum value allowed ('600'). -->
<!-- expect: unbounded_waits.xml:12:15: error: Element 'liveliness', attribute 'lease': [facet 'maxInclusive'] The value '1e9' is greater than the maximum value allowed ('60'). -->
<!-- expect: unbounded_waits.xml:15:16: error: component 'counter': Element 'trigger', attribute 'period': [facet 'maxInclusive'] The value '7200' is greater than the maximum value allowed ('3600'). -->
<deployment domain="98" time_mode="realtime" match_timeout="1e6" stop_timeout="86400">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <liveliness lease="1e9"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="7200"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
