#include "singularis/record/type_catalog.hpp"

#include "singularis/cdr/omgidl.hpp"
#include "singularis/framework/participant.hpp"
#include "singularis/framework/type_advertisement.hpp"

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <condition_variable>
#include <iostream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

namespace singularis::record {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

bool scopedName(const std::string& s) {
  static const std::regex name("(::)?[A-Za-z_][A-Za-z0-9_]*(::[A-Za-z_][A-Za-z0-9_]*)*");
  return s.size() <= 255 && std::regex_match(s, name);
}

// A generated string member as std::string (a bounded string may be a fastcdr fixed_string).
template <class S>
std::string str(const S& s) {
  return std::string(s.c_str(), s.size());
}

std::string guidText(const eprosima::fastrtps::rtps::GUID_t& g) {
  std::ostringstream o;
  o << g;
  return o.str();
}

}  // namespace

struct TypeCatalog::Impl : fdds::DataReaderListener {
  TypeCatalogOptions opt;
  std::ostream& log;
  std::vector<framework::TopicType> known;

  mutable std::mutex mutex;
  mutable std::condition_variable learned_cv;
  std::map<std::string, std::unique_ptr<LearnedType>> learned;  // by DDS name; never erased
  std::map<std::string, std::chrono::steady_clock::time_point> first_asked;
  std::vector<std::string> problems;
  std::set<std::string> reported;  // "type|writer" pairs already reported

  framework::DdsParticipant* participant = nullptr;
  fdds::DataReader* reader = nullptr;

  Impl(std::vector<framework::TopicType> k, TypeCatalogOptions o)
      : opt(std::move(o)), log(opt.log ? *opt.log : std::cerr), known(std::move(k)) {}

  const framework::TopicType* knownType(const std::string& name) const {
    for (const framework::TopicType& t : known)
      if (t.dds_name == name) return &t;
    return nullptr;
  }

  void problem(const std::string& key, const std::string& what) {  // under `mutex`
    if (!reported.insert(key).second || problems.size() >= 100) return;
    problems.push_back(what);
    log << opt.who << ": warning: " << what << "\n";
  }

  // A DDS thread: every description the reader holds (the generated type's deserializer checks
  // every length against the bytes; a bounded string longer than its bound is cut to it).
  void on_data_available(fdds::DataReader* r) override {
    auto d = std::make_unique<msg::TypeDescription>();  // 64 KiB: not on the stack
    fdds::SampleInfo info;
    while (r->take_next_sample(d.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      add(*d, guidText(info.sample_identity.writer_guid()));
    }
  }

  void add(const msg::TypeDescription& d, const std::string& writer) {
    const std::string name = str(d.type_name()), idl = str(d.idl());
    const std::string from = "the description of type '" + name + "' written by process '" + str(d.process()) +
                             "' of deployment '" + str(d.deployment()) + "' (writer " + writer + ")";
    std::lock_guard<std::mutex> lock(mutex);
    if (knownType(name) != nullptr) {
      const framework::TopicType& k = *knownType(name);
      if (idl != k.idl)
        problem(name + "|" + writer + "|differs",
                from + " has another IDL text than the catalog's (a plugin of another version?): the catalog's is used");
      return;
    }
    const auto it = learned.find(name);
    if (it != learned.end()) {
      if (idl != it->second->type.idl)
        problem(name + "|" + writer + "|differs", from + " has another IDL text than the one learned from writer " +
                                                      it->second->writer_guid + ": the first is used");
      return;
    }
    if (learned.size() >= kMaxLearnedTypes) {
      problem("|full", from + " is ignored: " + std::to_string(kMaxLearnedTypes) + " types were learned already");
      return;
    }
    std::string why;
    std::optional<framework::TopicType> t = checkDescription(name, idl, why);
    if (!t) {
      problem(name + "|" + writer, from + " is refused: " + why);
      return;
    }
    auto l = std::make_unique<LearnedType>();
    l->type = std::move(*t);
    l->deployment = str(d.deployment());
    l->process = str(d.process());
    l->writer_guid = writer;
    learned.emplace(name, std::move(l));
    learned_cv.notify_all();
  }
};

std::optional<framework::TopicType> TypeCatalog::checkDescription(const std::string& type_name, const std::string& idl,
                                                                  std::string& why) {
  if (!scopedName(type_name)) {
    why = "'" + type_name + "' is not a scoped IDL type name";
    return std::nullopt;
  }
  if (idl.size() > msg::TYPE_IDL_LENGTH) {
    why = "its IDL text is longer than " + std::to_string(msg::TYPE_IDL_LENGTH) + " bytes";
    return std::nullopt;
  }
  std::optional<std::uint64_t> bound;
  try {
    cdr::Limits limits;
    limits.max_text = msg::TYPE_IDL_LENGTH;
    const cdr::Schema schema(idl, limits);
    if (!schema.hasStruct(type_name)) {
      why = "its IDL text does not define struct " + type_name;
      return std::nullopt;
    }
    bound = schema.maxSerializedSize(type_name);
  } catch (const cdr::SchemaError& e) {
    why = std::string("its IDL text does not parse: ") + e.what();
    return std::nullopt;
  }
  if (bound && *bound > kMaxLearnedSampleSize) {
    why = "its samples may be " + std::to_string(*bound) + " bytes, more than the " +
          std::to_string(kMaxLearnedSampleSize) + " accepted from a learned type";
    return std::nullopt;
  }
  framework::TopicType t;
  t.dds_name = type_name.rfind("::", 0) == 0 ? type_name.substr(2) : type_name;
  const std::size_t colon = t.dds_name.rfind(':');
  t.name = colon == std::string::npos ? t.dds_name : t.dds_name.substr(colon + 1);
  t.bounded = bound.has_value();
  t.max_serialized_size = bound ? static_cast<std::uint32_t>(*bound) : kUnboundedSampleSize;
  t.idl = idl;
  return t;
}

TypeCatalog::TypeCatalog(std::vector<framework::TopicType> known, TypeCatalogOptions options)
    : impl_(std::make_unique<Impl>(std::move(known), std::move(options))) {}

TypeCatalog::~TypeCatalog() { stop(); }

bool TypeCatalog::learnFrom(framework::DdsParticipant& participant) {
  Impl& m = *impl_;
  if (m.reader != nullptr) return true;
  // (The participant's one topic of that name: a TypeAdvertiser on it shares it.)
  fdds::Topic* topic = participant.topic(framework::kTypeTopic, framework::TopicTraits<msg::TypeDescription>::type());
  m.reader = participant.subscriber()->create_datareader(topic, framework::typeReaderQos(participant), &m,
                                                         fdds::StatusMask::data_available());
  if (m.reader == nullptr) {  // (with DDS Security: an identity that may not read it)
    m.log << m.opt.who << ": warning: Fast DDS could not create a reader of the type topic '" << framework::kTypeTopic
          << "': only the types of the catalog are known\n";
    return false;
  }
  m.participant = &participant;
  return true;
}

void TypeCatalog::stop() {
  Impl& m = *impl_;
  if (m.reader == nullptr) return;
  // The listener may be running: set_listener waits for it (Fast DDS 2.9 takes the reader's
  // listener mutex), then the reader goes.
  m.reader->set_listener(nullptr);
  if (m.participant->get() != nullptr) m.participant->subscriber()->delete_datareader(m.reader);
  m.reader = nullptr;
}

const framework::TopicType* TypeCatalog::find(const std::string& dds_name) const {
  if (const framework::TopicType* t = impl_->knownType(dds_name)) return t;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const auto it = impl_->learned.find(dds_name);
  return it == impl_->learned.end() ? nullptr : &it->second->type;
}

TypeCatalog::Lookup TypeCatalog::lookup(const std::string& dds_name, const framework::TopicType*& type) {
  type = find(dds_name);
  if (type != nullptr) return Lookup::kKnown;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const auto first = impl_->first_asked.emplace(dds_name, now).first->second;
  return now - first < std::chrono::duration<double>(impl_->opt.learn_wait_s) ? Lookup::kWaiting : Lookup::kUnknown;
}

const framework::TopicType* TypeCatalog::waitFor(const std::string& dds_name, double timeout_s) const {
  if (const framework::TopicType* t = impl_->knownType(dds_name)) return t;
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->learned_cv.wait_for(lock, std::chrono::duration<double>(std::max(0.0, timeout_s)),
                             [&] { return impl_->learned.count(dds_name) > 0; });
  const auto it = impl_->learned.find(dds_name);
  return it == impl_->learned.end() ? nullptr : &it->second->type;
}

std::string TypeCatalog::unknownReason(const std::string& dds_name) const {
  std::string s = "type '" + dds_name + "' is neither in the type catalog (the framework's types and those of the "
                  "plugins given) nor described on " + framework::kTypeTopic + " by the program that writes it";
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const std::string& p : impl_->problems)
    if (p.find("type '" + dds_name + "'") != std::string::npos) {
      s += " (" + p + ")";
      break;
    }
  return s;
}

std::vector<LearnedType> TypeCatalog::learned() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<LearnedType> v;
  for (const auto& [name, l] : impl_->learned) v.push_back(*l);
  return v;
}

std::vector<std::string> TypeCatalog::problems() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->problems;
}

}  // namespace singularis::record
