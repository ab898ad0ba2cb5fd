#include "dds_entities.hpp"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <atomic>
#include <iterator>
#include <sstream>
#include <chrono>
#include <thread>

namespace singularis::framework::rt {

using detail::PortAccess;

namespace {

std::string endpointList(const std::vector<Deployment::Endpoint>& v, const char* kind) {
  std::string s;
  for (const Deployment::Endpoint& e : v)
    s += std::string(s.empty() ? "" : "; ") + "the " + kind + " of process '" + e.process->name + "' component '" +
         e.component->name + "' port '" + e.binding->port + "'";
  return s;
}

// Whom the endpoint of binding `b` waits for: the deployment's endpoints of the other kind on its
// topic, the <external> ones, the readers of --extra-readers.
std::string waitsFor(const PortBinding& b, const Deployment& dep, int extra_readers) {
  const bool writer = b.direction == PortDirection::kOutput;
  const PortDirection other = writer ? PortDirection::kInput : PortDirection::kOutput;
  std::string s = endpointList(dep.endpoints(b.topic, other), writer ? "reader" : "writer");
  for (const ExternalSpec* x : dep.externalsOf(b.topic, other)) s += (s.empty() ? "" : "; ") + x->describe();
  if (writer && extra_readers > 0)
    s += (s.empty() ? "" : "; ") + std::to_string(extra_readers) + " reader" + (extra_readers == 1 ? "" : "s") +
         " outside the deployment (deploy --extra-readers: the recorder)";
  return s;
}

}  // namespace

void DdsEntities::open() {
  const ProcessSpec& p = *ctx_.process;
  for (const ProfileFileSpec& f : ctx_.d.profile_files)
    if (!loadProfileFile(f.path))
      throw RuntimeError(f.where.str() + ": Fast DDS could not load the QoS profile file '" + f.file + "'");
  ParticipantOptions o;
  o.name = "singularis/" + (ctx_.d.name.empty() ? std::string("deployment") : ctx_.d.name) + "/" + p.name;
  o.profile = p.participant_profile;
  o.properties = ctx_.participantProperties();
  o.context = p.where.str() + ": " + ctx_.name();
  o.listener = &discovery_;
  o.incompatible_qos = true;
  try {
    participant_ = std::make_unique<DdsParticipant>(ctx_.domain, o);
    participant_->publisher();
    participant_->subscriber();
  } catch (const DdsSetupError& e) {
    participant_.reset();
    throw RuntimeError(e.what());
  }
  std::vector<std::string> own;
  for (const ProcessSpec& q : ctx_.d.processes)
    own.push_back("singularis/" + (ctx_.d.name.empty() ? std::string("deployment") : ctx_.d.name) + "/" + q.name);
  filters_.setOwnNames(std::move(own));
  data_sharing_domain_ = dataSharingDomain(ctx_.d.name);
  if (participant_->get()->register_content_filter_factory(TrustFilterFactory::kClassName, &filters_) !=
      ReturnCode_t::RETCODE_OK)
    throw RuntimeError(o.context + ": Fast DDS could not register the content filter of the deployment's writers");
}

void DdsEntities::restrictDataSharing(fdds::DataSharingQosPolicy& q) const {
  if (q.kind() == fdds::OFF || !q.domain_ids().empty()) return;  // off, or the profile names its own domains
  q.add_domain_id(data_sharing_domain_);
}

void DdsEntities::advertiseTypes() {
  try {
    if (!types_) types_ = std::make_unique<TypeAdvertiser>(*participant_, ctx_.d.name, ctx_.process->name);
  } catch (const DdsSetupError& e) {
    throw RuntimeError(ctx_.process->where.str() + ": " + ctx_.name() + ": " + e.what());
  }
  for (const std::string& w : types_->advertise(participant_->types()))
    ctx_.log << "singularis: warning: " << ctx_.name() << ": " << w << "\n";
}

fdds::Publisher* DdsEntities::publisher() { return participant_->publisher(); }
fdds::Subscriber* DdsEntities::subscriber() { return participant_->subscriber(); }

fdds::Topic* DdsEntities::topic(const std::string& name, const TopicType& type) {
  try {
    return participant_->topic(name, type);
  } catch (const DdsSetupError& e) {
    throw RuntimeError(e.what());
  }
}

bool DdsEntities::writtenOnSharedExecutor(const Instance& in, const PortBinding& b, const Deployment& dep,
                                          const ProcessSpec* here) const {
  if (!runsOnSharedExecutor(*here, *in.spec)) return false;
  if (b.direction != PortDirection::kInput) return false;
  const auto writers = dep.endpoints(b.topic, PortDirection::kOutput);
  if (writers.empty()) return false;
  for (const Deployment::Endpoint& e : writers)
    if (e.process != here || !runsOnSharedExecutor(*here, *e.component)) return false;
  return true;
}

bool DdsEntities::isLocal(const Instance& in, const PortBinding& b, const Deployment& dep,
                          const ProcessSpec* here) const {
  if (!writtenOnSharedExecutor(in, b, dep, here)) return false;
  const TriggerSpec& trigger = in.spec->trigger;
  if (trigger.kind != TriggerSpec::Kind::kData ||
      std::find(trigger.inputs.begin(), trigger.inputs.end(), b.port) == trigger.inputs.end())
    return true;
  const PortBase* port = in.comp->findPort(b.port);
  const bool holds_back = dep.time_mode == TimeMode::kLockstep || (port != nullptr && port->options().lossless);
  if (!holds_back) return true;
  // A trigger input that may not lose a cycle, of a component with a trigger input from DDS: see
  // the header. Every trigger input local, or none.
  for (const PortBinding& other : in.spec->bindings)
    if (other.direction == PortDirection::kInput &&
        std::find(trigger.inputs.begin(), trigger.inputs.end(), other.port) != trigger.inputs.end() &&
        !writtenOnSharedExecutor(in, other, dep, here))
      return false;
  return true;
}

std::unique_ptr<DdsWriter> DdsEntities::makeWriter(Instance& in, const PortBinding& b, const Deployment& dep,
                                                   const std::string& where) {
  PortBase* p = in.comp->findPort(b.port);
  fdds::Topic* t = topic(b.topic, p->type());
  auto w = std::make_unique<DdsWriter>();
  w->port = static_cast<OutputBase*>(p);
  w->binding = &b;
  fdds::DataWriterQos wq;
  if (publisher()->get_datawriter_qos_from_profile(b.qos, wq) != ReturnCode_t::RETCODE_OK)
    throw RuntimeError(where + who(ctx_, in, b.port) + ": no data_writer profile '" + b.qos + "'");
  restrictDataSharing(wq.data_sharing());
  w->writer = publisher()->create_datawriter(t, wq, nullptr, fdds::StatusMask::none());
  if (w->writer == nullptr)
    throw RuntimeError(where + who(ctx_, in, b.port) + ": Fast DDS could not create a writer on topic '" + b.topic +
                       "' with profile '" + b.qos + "'");
  w->expected_readers = static_cast<int>(dep.endpoints(b.topic, PortDirection::kInput).size()) +
                        dep.externalCount(b.topic, PortDirection::kInput) + ctx_.opt.extra_readers;
  w->waits_for = waitsFor(b, dep, ctx_.opt.extra_readers);
  return w;
}

DdsReader DdsEntities::makeReader(Instance& in, const PortBinding& b, const Deployment& dep,
                                  const std::string& where) {
  PortBase* p = in.comp->findPort(b.port);
  fdds::Topic* t = topic(b.topic, p->type());
  DdsReader r;
  r.port = static_cast<InputBase*>(p);
  r.binding = &b;
  const int own = static_cast<int>(dep.endpoints(b.topic, PortDirection::kOutput).size());
  // A topic the deployment writes: the reader reads it through the filter that keeps foreign
  // writers' samples out of its history (trust_filter.hpp).
  fdds::TopicDescription* read_from = t;
  if (own > 0) {
    const std::string key = filters_.add(r.port);
    read_from = participant_->get()->create_contentfilteredtopic(
        b.topic + "/singularis_trusted_" + std::to_string(filtered_topics_++), t, TrustFilterFactory::kExpression,
        {key}, TrustFilterFactory::kClassName);
    if (read_from == nullptr)
      throw RuntimeError(where + who(ctx_, in, b.port) + ": Fast DDS could not create the filtered topic of '" +
                         b.topic + "' (the deployment's writers only)");
    r.filter = filters_.find(key);
  }
  fdds::DataReaderQos rq;
  if (subscriber()->get_datareader_qos_from_profile(b.qos, rq) != ReturnCode_t::RETCODE_OK)
    throw RuntimeError(where + who(ctx_, in, b.port) + ": no data_reader profile '" + b.qos + "'");
  restrictDataSharing(rq.data_sharing());
  r.reader = subscriber()->create_datareader(read_from, rq, nullptr, fdds::StatusMask::none());
  if (r.reader == nullptr)
    throw RuntimeError(where + who(ctx_, in, b.port) + ": Fast DDS could not create a reader on topic '" + b.topic +
                       "' with profile '" + b.qos + "'");
  r.expected_writers = own + dep.externalCount(b.topic, PortDirection::kOutput);
  r.waits_for = waitsFor(b, dep, 0);
  // A topic the deployment writes: only the deployment's participants may write it. One that no
  // component writes is an external input (an <external role="writer">, a replayer, a tool): any
  // writer (the validator refuses an external writer of a topic a component writes).
  if (own > 0) r.trusted = &trusted_;
  return r;
}

void DdsEntities::finishWriter(DdsWriter& w) const {
  const fdds::DataWriterQos q = w.writer->get_qos();
  if (ctx_.d.time_mode == TimeMode::kLockstep && q.history().kind == fdds::KEEP_ALL_HISTORY_QOS &&
      q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS && q.resource_limits().max_samples > 0)
    w.ack_every = std::max(1, q.resource_limits().max_samples / 4);
  PortAccess::setWriter(*w.port, &w);
}

void DdsEntities::attachConditions(Instance& in) {
  for (const DdsReader& r : in.readers) {
    fdds::StatusCondition& c = r.reader->get_statuscondition();
    c.set_enabled_statuses(fdds::StatusMask::data_available());
    in.waitset.attach_condition(c);
  }
  in.waitset.attach_condition(in.wake);
  in.attached = true;
}

void DdsEntities::detachConditions(Instance& in) {
  if (!in.attached) return;
  for (const DdsReader& r : in.readers) in.waitset.detach_condition(r.reader->get_statuscondition());
  in.waitset.detach_condition(in.wake);
  in.attached = false;
}

void DdsEntities::connect(InstanceList& instances) {
  for (auto& in : instances) {
    for (const PortBinding& b : in->spec->bindings) {
      if (b.direction == PortDirection::kOutput) {
        in->writers.push_back(makeWriter(*in, b, ctx_.d, b.where.str() + ": "));
        finishWriter(*in->writers.back());
      } else if (!isLocal(*in, b, ctx_.d, ctx_.process)) {  // a local one is fed by its writers directly
        in->readers.push_back(makeReader(*in, b, ctx_.d, b.where.str() + ": "));
      }
    }
    attachConditions(*in);
  }
  // Local deliveries: each writer of the topic feeds the input, and has one DDS reader less to match.
  for (auto& in : instances)
    for (const PortBinding& b : in->spec->bindings) {
      if (!isLocal(*in, b, ctx_.d, ctx_.process)) continue;
      auto* port = static_cast<InputBase*>(in->comp->findPort(b.port));
      for (auto& out : instances)
        for (auto& w : out->writers)
          if (w->binding->topic == b.topic) {
            w->local.push_back(port);
            --w->expected_readers;
          }
    }
}

bool DdsEntities::connectLoaded(Instance& in, const Deployment& nd, bool on_executor, InstanceList& instances,
                                std::string& why) {
  const ProcessSpec* here = nd.findProcess(ctx_.process->name);
  for (const PortBinding& b : in.spec->bindings) {
    if (b.direction != PortDirection::kOutput) continue;
    std::vector<InputBase*> local;
    for (auto& x : instances)
      for (const PortBinding& xb : x->spec->bindings) {
        if (xb.direction != PortDirection::kInput || xb.topic != b.topic) continue;
        auto* xp = static_cast<InputBase*>(x->comp->findPort(xb.port));
        bool dds = false;
        for (const DdsReader& r : x->readers) dds = dds || r.port == xp;
        if (dds) continue;
        if (!on_executor) {
          why = who(ctx_, *x, xb.port) + " reads topic '" + b.topic +
                "' by the shared executor's local delivery (it has no DDS reader), which a component on a thread "
                "of its own cannot feed (load a data-triggered component without a <scheduling>, or run process '" +
                ctx_.process->name + "' with executor=\"dedicated\")";
          return false;
        }
        local.push_back(xp);
      }
    in.writers.push_back(makeWriter(in, b, nd, ""));
    in.writers.back()->local = std::move(local);
  }
  for (const PortBinding& b : in.spec->bindings) {
    if (b.direction != PortDirection::kInput) continue;
    auto* port = static_cast<InputBase*>(in.comp->findPort(b.port));
    topic(b.topic, port->type());
    if (on_executor && isLocal(in, b, nd, here)) {
      for (auto& x : instances)
        for (auto& w : x->writers)
          if (w->binding->topic == b.topic) in.adopt_feeds.emplace_back(w.get(), port);
      for (auto& w : in.writers)
        if (w->binding->topic == b.topic) w->local.push_back(port);
      continue;
    }
    in.readers.push_back(makeReader(in, b, nd, ""));
  }
  for (auto& w : in.writers) {
    w->expected_readers -= static_cast<int>(w->local.size());
    finishWriter(*w);
  }
  attachConditions(in);
  advertiseTypes();  // a loaded component's plugin may bring types of its own
  return true;
}

void DdsEntities::disconnectLoaded(Instance& in) {
  detachConditions(in);
  for (auto& w : in.writers) {
    PortAccess::setWriter(*w->port, nullptr);
    if (w->writer != nullptr) publisher()->delete_datawriter(w->writer);
  }
  for (DdsReader& r : in.readers)
    if (r.reader != nullptr) subscriber()->delete_datareader(r.reader);
  in.writers.clear();
  in.readers.clear();
  in.adopt_feeds.clear();
}

std::vector<DdsEntities::Unmatched> DdsEntities::unmatchedEndpoints(const Instance& in) const {
  std::vector<Unmatched> v;
  for (const auto& w : in.writers) {
    fdds::PublicationMatchedStatus st;
    w->writer->get_publication_matched_status(st);
    if (st.current_count >= w->expected_readers) continue;
    std::string what = std::to_string(st.current_count) + " of " + std::to_string(w->expected_readers) +
                       " readers of topic '" + w->binding->topic + "' matched (it waits for " + w->waits_for + ")";
    fdds::OfferedIncompatibleQosStatus q;
    if (w->writer->get_offered_incompatible_qos_status(q) == ReturnCode_t::RETCODE_OK && q.total_count > 0)
      what += std::string("; DDS found an incompatible ") + policyName(q.last_policy_id) + " QoS";
    for (const std::string& x : discovery_.incompatibleWith(w->binding->topic, qosOf(*w), true)) what += "; " + x;
    v.push_back({w->binding, what});
  }
  for (const DdsReader& r : in.readers) {
    fdds::SubscriptionMatchedStatus st;
    r.reader->get_subscription_matched_status(st);
    if (st.current_count >= r.expected_writers) continue;
    std::string what = std::to_string(st.current_count) + " of " + std::to_string(r.expected_writers) +
                       " writers of topic '" + r.binding->topic + "' matched (it waits for " + r.waits_for + ")";
    fdds::RequestedIncompatibleQosStatus q;
    if (r.reader->get_requested_incompatible_qos_status(q) == ReturnCode_t::RETCODE_OK && q.total_count > 0)
      what += std::string("; DDS found an incompatible ") + policyName(q.last_policy_id) + " QoS";
    for (const std::string& x : discovery_.incompatibleWith(r.binding->topic, qosOf(r), false)) what += "; " + x;
    v.push_back({r.binding, what});
  }
  return v;
}

std::string DdsEntities::unmatched(const Instance& in) const {
  std::string msg;
  for (const Unmatched& u : unmatchedEndpoints(in))
    msg += (msg.empty() ? "" : "; ") + std::string("port '") + u.binding->port + "': " + u.what;
  return msg;
}

std::string DdsEntities::waitingInputs(const Instance& in, bool only_empty) const {
  std::string msg;
  for (const InputBase* port : in.trigger_inputs) {
    const std::uint64_t got = port->received();
    if (only_empty && got > 0) continue;
    const DdsReader* r = nullptr;
    for (const DdsReader& x : in.readers)
      if (x.port == port) r = &x;
    std::string what = "input '" + port->name() + "' (topic '" + port->topic() + "') " +
                       (got == 0 ? std::string("has no sample yet") : "received " + std::to_string(got) + " samples");
    if (r == nullptr) {
      what += " (delivered within this process by its writer's component)";
    } else {
      fdds::SubscriptionMatchedStatus st;
      r->reader->get_subscription_matched_status(st);
      what += "; " + std::to_string(st.current_count) + " of " + std::to_string(r->expected_writers) +
              " writers matched (it waits for " + r->waits_for + ")";
      fdds::RequestedIncompatibleQosStatus q;
      if (r->reader->get_requested_incompatible_qos_status(q) == ReturnCode_t::RETCODE_OK && q.total_count > 0)
        what += "; DDS found an incompatible " + std::string(policyName(q.last_policy_id)) + " QoS (" +
                std::to_string(q.total_count) + (q.total_count == 1 ? " time)" : " times)");
      const std::vector<std::string> seen = discovery_.describeEndpoints(port->topic(), true);
      if (seen.empty()) what += "; no writer of the topic is seen on domain " + std::to_string(ctx_.domain);
      for (const std::string& s : seen) what += "; writer seen: " + s;
      for (const std::string& x : discovery_.incompatibleWith(port->topic(), qosOf(*r), false)) what += "; " + x;
    }
    msg += (msg.empty() ? "" : "; ") + what;
  }
  return msg;
}

void DdsEntities::waitForMatches(InstanceList& instances, const std::function<void()>& poll) {
  const double timeout = ctx_.matchTimeout();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (true) {
    noticeIncompatible(instances, false);
    bool all = true;
    for (auto& in : instances) all = all && unmatchedEndpoints(*in).empty();
    if (all) {
      settleExternalReaders(instances);
      return;
    }
    poll();
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  noticeIncompatible(instances, false);
  std::string msg = ctx_.name() + ": not every writer and reader matched within " + std::to_string(timeout) +
                    " s (are the other processes running, on domain " + std::to_string(ctx_.domain) + "?):";
  for (auto& in : instances)
    for (const Unmatched& u : unmatchedEndpoints(*in))
      msg += "\n  " + u.binding->where.str() + ": " + who(ctx_, *in, u.binding->port) + ": " + u.what;
  throw RuntimeError(msg);
}

GuidPrefix DdsEntities::prefix() const {
  GuidPrefix p{};
  const auto& g = participant_->get()->guid().guidPrefix;
  std::copy(std::begin(g.value), std::end(g.value), p.begin());
  return p;
}

void DdsEntities::trustParticipants(const std::vector<GuidPrefix>& others) {
  std::vector<GuidPrefix> all{prefix()};
  all.insert(all.end(), others.begin(), others.end());
  trusted_.fix(all);
}

void DdsEntities::noticeForeign(InstanceList& instances) const {
  for (auto& in : instances)
    for (DdsReader& r : in->readers) {
      if (r.foreign_logged != 0) continue;
      // (acquire: the first writer's GUID was written before the count became non-zero)
      const std::uint64_t n = r.port->foreignSamples();
      std::atomic_thread_fence(std::memory_order_acquire);
      if (n == 0) continue;
      r.foreign_logged = n;
      // The first refused by the reader's filter, or else by the take.
      std::array<std::uint8_t, 16> first = r.first_foreign;
      if (r.filter != nullptr) r.filter->firstRefused(first);
      // One write: the processes of a deployment share a stderr, and an unbuffered stream writes each piece.
      std::ostringstream line;
      line << "singularis: warning: " << who(ctx_, *in, r.binding->port) << ": refused " << n
           << (n == 1 ? " sample" : " samples") << " of topic '" << r.binding->topic << "' from writer GUID "
           << guidText(first.data(), first.size()) << ", not of deployment '" << ctx_.d.name
           << "' (only the deployment's participants may write a topic it writes; more are counted, not logged)\n";
      ctx_.log << line.str() << std::flush;
    }
}

void DdsEntities::noticeUndeclaredReaders(InstanceList& instances) const {
  for (auto& in : instances)
    for (auto& w : in->writers) {
      if (w->ack_every == 0 || w->writer == nullptr) continue;  // it never waits for its readers
      fdds::PublicationMatchedStatus st;
      w->writer->get_publication_matched_status(st);
      // A best-effort reader outside the deployment (a live bridge, topic echo) never holds the
      // writer back: it is not counted.
      const std::vector<RemoteEndpoint> readers = discovery_.endpoints(w->binding->topic, false);
      int best_effort_outside = 0;
      for (const RemoteEndpoint& e : readers)
        if (!trusted_.trustsGuid(e.guid.data()) && e.qos.reliability == EndpointQos::Reliability::kBestEffort)
          ++best_effort_outside;
      const int counted = st.current_count - best_effort_outside;
      if (counted <= std::max(w->expected_readers, w->undeclared_logged)) continue;
      w->undeclared_logged = counted;
      std::ostringstream line;  // one write, as noticeForeign's
      line << "singularis: warning: " << who(ctx_, *in, w->binding->port) << ": " << counted
           << " reliable readers of topic '" << w->binding->topic << "' matched, the deployment declares " << w->expected_readers
           << " (" << w->waits_for << ")";
      for (const RemoteEndpoint& e : readers) {
        if (trusted_.trustsGuid(e.guid.data()) || e.qos.reliability == EndpointQos::Reliability::kBestEffort) continue;
        line << "; reader " << guidText(e.guid.data(), e.guid.size()) << " of " << discovery_.participant(e.guid.data())
             << ", not of deployment '" << ctx_.d.name << "'";
      }
      line << ": this writer waits for every reliable reader's acknowledgements (lockstep flow control), so a "
              "reader that does not acknowledge stops the run within 30 s (declare an outside reader with "
              "<external topic=\"" << w->binding->topic << "\" role=\"reader\"/>; DDS Security keeps undeclared "
              "participants out)\n";
      ctx_.log << line.str() << std::flush;
    }
}

void DdsEntities::settleExternalReaders(InstanceList& instances) const {
  bool any = false;
  for (auto& in : instances)
    for (auto& w : in->writers) any = any || ctx_.d.externalCount(w->binding->topic, PortDirection::kInput) > 0;
  if (any) std::this_thread::sleep_for(std::chrono::duration<double>(kExternalReaderSettle));
}

EndpointQos DdsEntities::qosOf(const DdsWriter& w) const {
  return endpointQos(w.writer->get_qos().get_writerqos(w.writer->get_publisher()->get_qos(),
                                                       w.writer->get_topic()->get_qos()));
}

EndpointQos DdsEntities::qosOf(const DdsReader& r) const {
  return endpointQos(r.reader->get_qos().get_readerqos(r.reader->get_subscriber()->get_qos()));
}

void DdsEntities::noticeIncompatible(InstanceList& instances, bool throttled) {
  // Throttled: only when the listener has heard of something new, at most once per period.
  const std::uint64_t events = discovery_.incompatibleEvents();
  const std::int64_t now = monotonicNs();
  if (throttled && (events == incompatible_seen_ || now - incompatible_logged_ns_ < kIncompatibleLogPeriodNs)) return;
  incompatible_seen_ = events;
  incompatible_logged_ns_ = now;
  auto log = [&](const Instance& in, const PortBinding& b, std::uint32_t& logged, std::uint32_t total,
                 std::uint32_t policy, const std::vector<std::string>& remotes) {
    if (total <= logged) return;
    logged = total;
    std::ostringstream line;  // one write, as noticeForeign's
    line << "singularis: warning: " << who(ctx_, in, b.port) << ": topic '" << b.topic
         << "': DDS found an incompatible " << policyName(policy) << " QoS (" << total
         << (total == 1 ? " time" : " times") << ")";
    for (const std::string& x : remotes) line << "; " << x;
    line << "\n";
    ctx_.log << line.str() << std::flush;
  };
  for (auto& in : instances) {
    for (auto& w : in->writers) {
      fdds::OfferedIncompatibleQosStatus q;
      if (w->writer->get_offered_incompatible_qos_status(q) != ReturnCode_t::RETCODE_OK) continue;
      if (q.total_count > w->incompatible_logged)
        log(*in, *w->binding, w->incompatible_logged, q.total_count, q.last_policy_id,
            discovery_.incompatibleWith(w->binding->topic, qosOf(*w), true));
    }
    for (DdsReader& r : in->readers) {
      fdds::RequestedIncompatibleQosStatus q;
      if (r.reader->get_requested_incompatible_qos_status(q) != ReturnCode_t::RETCODE_OK) continue;
      if (q.total_count > r.incompatible_logged)
        log(*in, *r.binding, r.incompatible_logged, q.total_count, q.last_policy_id,
            discovery_.incompatibleWith(r.binding->topic, qosOf(r), false));
    }
  }
}

void DdsEntities::close(InstanceList& instances) {
  for (auto& in : instances) {
    for (auto& w : in->writers) PortAccess::setWriter(*w->port, nullptr);
    detachConditions(*in);
    in->writers.clear();
    in->readers.clear();
  }
  types_.reset();
  if (participant_) participant_->reset();
  participant_.reset();
}

}  // namespace singularis::framework::rt
