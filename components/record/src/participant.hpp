// The participant QoS of the recording tools (recorder, replayer): quick initial announcements
// (5 x 20 ms, as the deployments' singularis_participant profile) so that they discover a
// deployment at once, and a 10 s lease.
#pragma once

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace singularis::record::detail {

inline eprosima::fastdds::dds::DomainParticipantQos toolParticipantQos(const char* name) {
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  eprosima::fastdds::dds::DomainParticipantQos q = factory->get_default_participant_qos();
  q.name(name);
  auto& disc = q.wire_protocol().builtin.discovery_config;
  disc.initial_announcements.count = 5;
  disc.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 20000000u);
  disc.leaseDuration = eprosima::fastrtps::Duration_t(10, 0);
  disc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(2, 0);
  return q;
}

}  // namespace singularis::record::detail
