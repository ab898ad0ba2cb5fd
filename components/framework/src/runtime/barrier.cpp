#include "barrier.hpp"

#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <algorithm>
#include <chrono>
#include <thread>

namespace singularis::framework::rt {

namespace {
constexpr const char* kProcessTopic = "singularis/processes";
}  // namespace

void ProcessBarrier::create() {
  if (ctx_.d.processes.size() < 2) return;
  fdds::Topic* topic = dds_.topic(kProcessTopic, TopicTraits<msg::ProcessState>::type());
  // Framework-internal and not on the real-time path, so its QoS is fixed here: every process's
  // latest state reaches every other process whenever it joins (reliable, transient-local).
  fdds::DataWriterQos wq = dds_.publisher()->get_default_datawriter_qos();
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  wq.data_sharing().off();
  // A peer that dies without saying so (kill -9, a lost host) is noticed within a second.
  wq.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  wq.liveliness().lease_duration = eprosima::fastrtps::Duration_t(1, 0);
  wq.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0, 250000000u);
  fdds::DataReaderQos rq = dds_.subscriber()->get_default_datareader_qos();
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 64;
  rq.data_sharing().off();
  rq.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  rq.liveliness().lease_duration = eprosima::fastrtps::Duration_t(1, 0);
  writer_ = dds_.publisher()->create_datawriter(topic, wq);
  reader_ = dds_.subscriber()->create_datareader(topic, rq);
  if (writer_ == nullptr || reader_ == nullptr)
    throw RuntimeError("process '" + ctx_.process->name +
                       "': Fast DDS could not create the process-state writer or reader");
}

void ProcessBarrier::publish(std::uint16_t state, std::int64_t epoch, const std::string& reason) {
  if (writer_ == nullptr) return;
  msg::ProcessState s;
  s.deployment(ctx_.d.name.c_str());
  s.process(ctx_.process->name.c_str());
  s.state(state);
  s.epoch_ns(epoch);
  s.reason(reason.c_str());
  if (writer_->write(&s, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK)
    ctx_.log << "singularis: warning: process '" << ctx_.process->name << "': its state could not be published\n";
}

// A reader that has matched a writer from the writer's side only may still drop its first
// samples: each process therefore says when all of its own endpoints have matched, and no
// process activates a component before every process of the deployment has said so. Returns
// the largest epoch proposed.
std::int64_t ProcessBarrier::arrive(double timeout) {
  const std::int64_t proposal = monotonicNs() + 200000000LL;
  if (writer_ == nullptr) return proposal;
  publish(msg::PROCESS_READY, proposal, "");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (true) {
    pollStarting();
    std::string missing;
    for (const ProcessSpec& p : ctx_.d.processes)
      if (ready_.count(p.name) == 0) missing += (missing.empty() ? "" : ", ") + p.name;
    if (missing.empty()) break;
    if (std::chrono::steady_clock::now() > deadline)
      throw RuntimeError("process '" + ctx_.process->name + "': processes " + missing +
                         " of the deployment did not become ready within " + std::to_string(timeout) +
                         " s (started? on domain " + std::to_string(ctx_.domain) + "?)");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::int64_t epoch = 0;
  for (const auto& r : ready_) epoch = std::max(epoch, r.second);
  return epoch;
}

// While starting: records which processes are ready (and their epoch proposals); throws if
// another process failed to start, or if the start was cancelled (a signal).
void ProcessBarrier::pollStarting() {
  if (ctx_.opt.cancelled && ctx_.opt.cancelled())
    throw RuntimeError("process '" + ctx_.process->name + "': start cancelled");
  if (reader_ == nullptr) return;
  msg::ProcessState s;
  fdds::SampleInfo info;
  while (reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || s.deployment().to_string() != ctx_.d.name) continue;
    const std::string name = s.process().to_string();
    peers_[info.publication_handle] = name;
    if (s.state() == msg::PROCESS_READY || s.state() == msg::PROCESS_RUNNING) {
      std::int64_t& e = ready_[name];
      e = std::max(e, s.epoch_ns());
    } else if (name != ctx_.process->name && s.state() == msg::PROCESS_FAILED) {
      throw RuntimeError("process '" + ctx_.process->name + "': process '" + name +
                         "' of the deployment failed to start: " + s.reason().to_string());
    }
  }
}

std::optional<Runtime::WaitResult> ProcessBarrier::poll(std::string& reason) {
  if (reader_ == nullptr) return std::nullopt;
  std::optional<Runtime::WaitResult> result;
  msg::ProcessState s;
  fdds::SampleInfo info;
  while (reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || s.deployment().to_string() != ctx_.d.name) continue;
    const std::string name = s.process().to_string();
    if (name == ctx_.process->name) continue;
    peers_[info.publication_handle] = name;
    if (s.state() == msg::PROCESS_FAILED) {
      reason = "process '" + name + "' failed: " + s.reason().to_string();
      result = Runtime::WaitResult::kPeerFailed;
    } else if (s.state() == msg::PROCESS_STOPPING && !result) {
      reason = "process '" + name + "' stopped";
      result = Runtime::WaitResult::kPeerStopped;
    }
  }
  if (result) return result;
  fdds::LivelinessChangedStatus live;
  if (reader_->get_liveliness_changed_status(live) == ReturnCode_t::RETCODE_OK && live.not_alive_count_change > 0) {
    const auto it = peers_.find(live.last_publication_handle);
    reason = "process '" + (it != peers_.end() ? it->second : std::string("?")) +
                  "' is no longer alive (it died or its host is unreachable)";
    return Runtime::WaitResult::kPeerFailed;
  }
  return std::nullopt;
}

}  // namespace singularis::framework::rt
