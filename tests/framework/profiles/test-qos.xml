<?xml version="1.0" encoding="UTF-8"?>
<!-- Profiles for the validation corpus: each one differs from the shipped ones in one policy. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="only_writer">
      <qos><reliability><kind>BEST_EFFORT</kind></reliability></qos>
    </data_writer>
    <data_writer profile_name="slow_deadline">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <deadline><period><sec>0</sec><nanosec>10000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="fast_deadline">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <deadline><period><sec>0</sec><nanosec>1000000</nanosec></period></deadline>
      </qos>
    </data_reader>
    <data_reader profile_name="transient_local">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>
    <data_reader profile_name="manual_liveliness">
      <qos>
        <liveliness><kind>MANUAL_BY_TOPIC</kind></liveliness>
      </qos>
    </data_reader>
    <data_reader profile_name="short_lease">
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>0</sec><nanosec>10000000</nanosec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
    <data_writer profile_name="exclusive">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
      </qos>
    </data_writer>
    <data_writer profile_name="partition_a">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <partition><names><name>A</name></names></partition>
      </qos>
    </data_writer>
    <data_writer profile_name="forced_sharing_dynamic">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <data_sharing><kind>ON</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </data_writer>
  </profiles>
</dds>
