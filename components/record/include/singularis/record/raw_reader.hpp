// What every subscriber of raw samples shares (the recorder, the live bridge): which topics a
// discovered writer brings, the type catalog lookup, the RawType registration and the reader QoS
// that follows the writers'.
#pragma once

#include "singularis/framework/topic_type.hpp"
#include "singularis/record/recorder.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace singularis::record {

// The topic of a newly discovered writer, if `filter` accepts it (nullopt for other statuses, and
// for the type topic singularis/types: the tools' own, its content in every channel's schema).
std::optional<KnownTopic> discoveredTopic(const eprosima::fastrtps::rtps::WriterDiscoveryInfo& info,
                                          const TopicFilter& filter);

// The catalog's entry for a DDS type name, or null.
const framework::TopicType* findTopicType(const std::vector<framework::TopicType>& types, const std::string& dds_name);
// Why a topic of a type outside the catalog is not taken (`who`: "recorder", "bridge").
std::string notInCatalog(const std::string& dds_type, const std::string& who);

// Registers a RawType for `type` with `participant` once (`registered` remembers which; a type of
// that name the participant has already, a raw one registered by another user of it, is kept).
// Throws std::runtime_error.
void registerRawType(eprosima::fastdds::dds::DomainParticipant& participant, const framework::TopicType& type,
                     std::set<std::string>& registered);
// The participant's topic `name` of `type` read with raw readers: the one it has already (created
// by another user of the participant: the type catalog's reader of the type topic and a recorder's
// of the same topic share it), else a new one, with the raw type registered. Throws
// std::runtime_error.
eprosima::fastdds::dds::TopicDescription* rawTopic(eprosima::fastdds::dds::DomainParticipant& participant,
                                                   const std::string& name, const framework::TopicType& type);

// Reader QoS of a raw reader: RELIABLE KEEP_ALL for reliable writers (a lockstep loop then waits
// for it instead of losing samples), BEST_EFFORT with a deep history for best-effort writers (a
// realtime loop never waits), no data-sharing, heartbeats acknowledged at once. What the recorder
// subscribes with (reliable as its topic's writers) and the live tools, singularis bridge and
// topic echo / hz (best effort unless asked: a live tool never makes a writer wait).
eprosima::fastdds::dds::DataReaderQos rawReaderQos(eprosima::fastdds::dds::DataReaderQos base, bool reliable);

}  // namespace singularis::record
