<?xml version="1.0"?>
<!-- Periods shorter than kMinTriggerPeriod (10 us): a trigger's and the status topic's. -->
<!-- expect: period_too_short.xml:9:37: error: status period 1e-09 s is shorter than the 1e-05 s a thread woken by the system clock can keep -->
<!-- expect: period_too_short.xml:12:7: error: component 'counter': period 1e-09 s is shorter than the 1e-05 s a thread woken by the system clock can keep (clock_nanosleep wakes up 10-100 us late) -->
<deployment domain="98" time_mode="realtime">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <status topic="singularis/status" period="1e-9" qos="status"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="1e-9"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
