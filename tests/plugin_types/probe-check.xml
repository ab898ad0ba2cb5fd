<?xml version="1.0"?>
<!-- The reader side: probe_check, a reader of the plugin's generated type, fed by singularis replay
     (the topic is external: no writer in the deployment); it fails at the first sample whose
     fields differ from the formulas of Probe.idl and finishes after 100 correct samples. Lockstep:
     every replayed sample is a cycle of its own (a realtime data trigger takes the latest). -->
<deployment name="probe-check" domain="0" time_mode="lockstep" match_timeout="10">
  <profiles file="../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_probe"/>
  <topic name="probe" type="ProbeSample" external="true"/>
  <process name="main" participant_profile="singularis_participant">
    <component type="probe_check" name="check">
      <trigger inputs="in"/>
      <param name="expect" value="100"/>
      <input port="in" topic="probe" qos="lockstep_observer"/>
    </component>
  </process>
</deployment>
