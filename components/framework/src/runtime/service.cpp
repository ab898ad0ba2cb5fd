#include "service.hpp"

#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <pthread.h>

namespace singularis::framework::rt {

namespace {

bool deploymentHasGroups(const Deployment& d) {
  for (const ProcessSpec& p : d.processes)
    for (const ComponentSpec& c : p.components)
      if (!c.group.empty()) return true;
  return false;
}

}  // namespace

void ControlService::create() {
  if (!deploymentHasGroups(ctx_.d)) return;
  fdds::Topic* req = dds_.topic(kSwitchRequestTopic, TopicTraits<msg::SwitchRequest>::type());
  fdds::Topic* rep = dds_.topic(kSwitchReplyTopic, TopicTraits<msg::SwitchReply>::type());
  fdds::Topic* lreq = dds_.topic(kLoadRequestTopic, TopicTraits<msg::LoadRequest>::type());
  fdds::Topic* lrep = dds_.topic(kLoadReplyTopic, TopicTraits<msg::LoadReply>::type());
  // Every request and reply arrives, none is replayed to a late joiner.
  const fdds::DataReaderQos rq = serviceReaderQos(dds_.participant());
  const fdds::DataWriterQos wq = serviceWriterQos(dds_.participant());
  fdds::Publisher* pub = dds_.publisher();
  fdds::Subscriber* sub = dds_.subscriber();
  switch_reader_ = sub->create_datareader(req, rq, nullptr, fdds::StatusMask::none());
  switch_writer_ = pub->create_datawriter(rep, wq, nullptr, fdds::StatusMask::none());
  load_reader_ = sub->create_datareader(lreq, rq, nullptr, fdds::StatusMask::none());
  load_writer_ = pub->create_datawriter(lrep, wq, nullptr, fdds::StatusMask::none());
  load_reply_reader_ = sub->create_datareader(lrep, rq, nullptr, fdds::StatusMask::none());
  if (switch_reader_ == nullptr || switch_writer_ == nullptr || load_reader_ == nullptr || load_writer_ == nullptr ||
      load_reply_reader_ == nullptr)
    throw RuntimeError(ctx_.name() + ": Fast DDS could not create the switch service's endpoints");
  for (fdds::DataReader* r : {switch_reader_, load_reader_}) {
    fdds::StatusCondition& c = r->get_statuscondition();
    c.set_enabled_statuses(fdds::StatusMask::data_available());
    waitset_.attach_condition(c);
  }
  waitset_.attach_condition(wake_);
  attached_ = true;
}

void ControlService::start() {
  if (switch_reader_ == nullptr) return;
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "switch-service");
}

void ControlService::stop() {
  stop_.store(true);
  wake_.set_trigger_value(true);
  if (thread_.joinable()) thread_.join();
  if (attached_) {
    waitset_.detach_condition(switch_reader_->get_statuscondition());
    waitset_.detach_condition(load_reader_->get_statuscondition());
    waitset_.detach_condition(wake_);
    attached_ = false;
  }
}

void ControlService::release() {
  switch_reader_ = nullptr;
  switch_writer_ = nullptr;
  load_reader_ = nullptr;
  load_writer_ = nullptr;
  load_reply_reader_ = nullptr;
}

bool ControlService::mayAnswerRefusal() {
  const std::int64_t now = monotonicNs();
  if (now - refusal_window_ns_ > 1000000000LL) {
    refusal_window_ns_ = now;
    refusal_replies_ = 0;
  }
  return refusal_replies_++ < kRefusalRepliesPerSecond;
}

namespace {

std::string nameList(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& n : v) s += (s.empty() ? "'" : ", '") + printable(n, 63) + "'";
  return s.empty() ? "(none)" : s;
}

// The value of attribute `name` of the first <component ...> tag of a fragment, found by text
// search (the fragment comes from a sender not yet admitted: it is not parsed), "?" if absent.
std::string fragmentAttribute(const std::string& fragment, const char* name) {
  const std::size_t tag = fragment.find("<component");
  if (tag == std::string::npos) return "?";
  const std::size_t end = fragment.find('>', tag);
  const std::string head = fragment.substr(tag, end == std::string::npos ? std::string::npos : end - tag);
  const std::string key = std::string(" ") + name + "=\"";
  const std::size_t at = head.find(key);
  if (at == std::string::npos) return "?";
  const std::size_t from = at + key.size(), to = head.find('"', from);
  return to == std::string::npos ? "?" : printable(head.substr(from, to - from), 63);
}

}  // namespace

void ControlService::serveSwitch(const msg::SwitchRequest& r, const fdds::SampleInfo& info, std::int64_t arrival_ns) {
  if (!r.deployment().to_string().empty() && r.deployment().to_string() != ctx_.d.name) return;
  std::vector<std::string> names;
  for (const auto* list : {&r.activate(), &r.deactivate()})
    for (const auto& n : *list) names.push_back(n.to_string());
  if (switches_.ownerOf(names) != ctx_.process) return;
  for (msg::SwitchReply& old : recent_replies_)
    if (old.request_id() == r.request_id() && old.client() == r.client()) {
      if (switch_writer_->write(&old, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK)
        ctx_.log << "singularis: warning: process '" << ctx_.process->name << "': a switch reply could not be written\n";
      return;
    }
  SwitchSpec spec;
  for (const auto& n : r.activate()) spec.activate.push_back(n.to_string());
  for (const auto& n : r.deactivate()) spec.deactivate.push_back(n.to_string());
  spec.strict = r.strictness() != msg::SWITCH_BEST_EFFORT;
  spec.timeout = r.timeout() > 0.0 ? r.timeout() : 2.0;
  SwitchOutcome o;
  std::string refusal;
  const bool admitted = guard_.admit(info.publication_handle, false,
                                     "switch request (activate " + nameList(spec.activate) + ", deactivate " +
                                         nameList(spec.deactivate) + ")",
                                     refusal);
  if (!admitted) {
    if (!mayAnswerRefusal()) return;
    o.reason = "refused: " + refusal;
  } else if (r.strictness() != msg::SWITCH_STRICT && r.strictness() != msg::SWITCH_BEST_EFFORT)
    o.reason = "unknown strictness " + std::to_string(r.strictness()) + " (SWITCH_STRICT = 0, SWITCH_BEST_EFFORT = 1)";
  else
    o = switches_.request(spec, arrival_ns);
  msg::SwitchReply reply;
  reply.stamp().cycle(o.done ? o.effective_cycle : 0);
  reply.request_id(r.request_id());
  reply.client(r.client());
  reply.deployment(ctx_.d.name.substr(0, msg::NAME_LENGTH).c_str());
  reply.process(ctx_.process->name.substr(0, msg::NAME_LENGTH).c_str());
  reply.done(o.done);
  reply.requested_cycle(o.requested_cycle);
  reply.effective_cycle(o.effective_cycle);
  reply.latency(o.latency);
  for (const std::string& n : o.activated)
    if (reply.activated().size() < msg::MAX_SWITCH_NAMES) reply.activated().push_back(n.substr(0, msg::NAME_LENGTH));
  for (const std::string& n : o.deactivated)
    if (reply.deactivated().size() < msg::MAX_SWITCH_NAMES)
      reply.deactivated().push_back(n.substr(0, msg::NAME_LENGTH));
  reply.reason(o.reason.substr(0, msg::REASON_LENGTH).c_str());
  recent_replies_.push_back(reply);
  if (recent_replies_.size() > 64) recent_replies_.pop_front();
  if (switch_writer_->write(&reply, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK)
    ctx_.log << "singularis: warning: process '" << ctx_.process->name << "': a switch reply could not be written\n";
}

// The components other processes of the deployment have loaded (from their load replies), so
// that a switch request naming one is answered by that process only.
void ControlService::learnLoads() {
  msg::LoadReply r;
  fdds::SampleInfo info;
  while (load_reply_reader_->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || !r.done() || r.deployment().to_string() != ctx_.d.name) continue;
    // Only the deployment's own processes say what they loaded (an outsider's claim would send
    // switch requests naming that component to the wrong process).
    if (!dds_.trusted().trustsGuid(info.publication_handle.value)) continue;
    if (r.process().to_string() == ctx_.process->name) continue;
    switches_.learnLoad(r.component_name().to_string(), r.process().to_string());
  }
}


// A load request: answered by the process it names (the first process when it names none the
// deployment has, so that an unknown process is answered too).
void ControlService::serveLoad(const msg::LoadRequest& r, const fdds::SampleInfo& info) {
  if (!r.deployment().to_string().empty() && r.deployment().to_string() != ctx_.d.name) return;
  const ProcessSpec* target = ctx_.d.findProcess(r.process().to_string());
  if ((target != nullptr ? target : (ctx_.d.processes.empty() ? nullptr : &ctx_.d.processes.front())) != ctx_.process) return;
  for (msg::LoadReply& old : recent_load_replies_)
    if (old.request_id() == r.request_id() && old.client() == r.client()) {
      if (load_writer_->write(&old, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK)
        ctx_.log << "singularis: warning: process '" << ctx_.process->name << "': a load reply could not be written\n";
      return;
    }
  LoadOutcome o;
  std::string refusal;
  const std::string fragment = r.fragment().to_string();
  const std::string library = r.library().to_string();
  if (!guard_.admit(info.publication_handle, true,
                    "load request of component '" + fragmentAttribute(fragment, "name") + "' (type '" +
                        fragmentAttribute(fragment, "type") + "') into process '" + printable(r.process().to_string(), 63) +
                        "'" + (library.empty() ? std::string() : " from library '" + printable(library, 200) + "'"),
                    refusal)) {
    if (!mayAnswerRefusal()) return;
    o.component = fragmentAttribute(fragment, "name");
    o.reason = "refused: " + refusal;
  } else if (target == nullptr) {
    std::string names;
    for (const ProcessSpec& p : ctx_.d.processes) names += (names.empty() ? "" : ", ") + p.name;
    o.reason = "no process '" + r.process().to_string() + "' in deployment '" + ctx_.d.name + "'; its processes: " + names;
  } else {
    o = loader_.load(fragment, library, r.timeout());
  }
  msg::LoadReply reply;
  reply.request_id(r.request_id());
  reply.client(r.client());
  reply.deployment(ctx_.d.name.substr(0, msg::NAME_LENGTH).c_str());
  reply.process(ctx_.process->name.substr(0, msg::NAME_LENGTH).c_str());
  reply.component_name(o.component.substr(0, msg::NAME_LENGTH).c_str());
  reply.done(o.done);
  reply.reason(o.reason.substr(0, msg::REASON_LENGTH).c_str());
  recent_load_replies_.push_back(reply);
  if (recent_load_replies_.size() > 64) recent_load_replies_.pop_front();
  if (load_writer_->write(&reply, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK)
    ctx_.log << "singularis: warning: process '" << ctx_.process->name << "': a load reply could not be written\n";
}

void ControlService::run() {
  fdds::ConditionSeq active;
  const eprosima::fastrtps::Duration_t timeout(0, 100000000u);
  msg::SwitchRequest r;
  msg::LoadRequest lr;
  fdds::SampleInfo info;
  while (!stop_.load()) {
    learnLoads();
    while (!stop_.load() && load_reader_->take_next_sample(&lr, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) serveLoad(lr, info);
    learnLoads();
    while (!stop_.load() && switch_reader_->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) serveSwitch(r, info, monotonicNs());
    if (stop_.load()) break;
    waitset_.wait(active, timeout);
  }
}

}  // namespace singularis::framework::rt
