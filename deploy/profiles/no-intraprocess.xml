<?xml version="1.0" encoding="UTF-8"?>
<!--
  Turns Fast DDS's intra-process delivery off for the whole process (a library setting, so it
  applies to every participant of the process and must be loaded before the first one is
  created: name it in the deployment's <profiles> and the runtime loads it first thing).

  Why: measured on Fast DDS 2.9.1 (tests/framework/test_realtime.cpp), a best-effort write() to a
  reader in the same process allocates once on the heap through the intra-process path, and not
  at all through data-sharing. With intra-process delivery off, writers and readers of one process
  exchange samples through data-sharing like those of different processes on the host, so the
  realtime profiles (rt_state, rt_command) keep update() free of allocations. Use it for realtime
  deployments that run several components in one process. (Reliable profiles allocate inside
  Fast DDS either way: about ten times per write.)
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
</dds>
