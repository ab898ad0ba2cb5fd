<?xml version="1.0" encoding="UTF-8"?>
<!-- A profile file Fast DDS rejects as a whole: one misspelt element in one profile. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="fine">
      <qos><reliability><kind>BEST_EFFORT</kind></reliability></qos>
    </data_writer>
    <data_writer profile_name="misspelt">
      <qos>
        <relability><kind>BEST_EFFORT</kind></relability>
      </qos>
    </data_writer>
  </profiles>
</dds>
