#include "singularis/bridge/topic_source.hpp"

#include "singularis/record/raw_reader.hpp"

namespace singularis::bridge {

std::optional<framework::TopicType> TopicSource::typeOf(const record::KnownTopic& t) const {
  if (resolve) return resolve(t);
  const framework::TopicType* type = record::findTopicType(types, t.dds_type);
  if (type == nullptr) return std::nullopt;
  return *type;
}

}  // namespace singularis::bridge
