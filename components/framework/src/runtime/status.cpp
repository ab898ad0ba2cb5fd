#include "status.hpp"

#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>

#include <chrono>

namespace singularis::framework::rt {

void StatusPublisher::create() {
  const StatusSpec& st = ctx_.d.status;
  if (!st.enabled) return;
  fdds::Topic* topic = dds_.topic(st.topic, TopicTraits<msg::ComponentStatus>::type());
  writer_ = st.qos.empty() ? dds_.publisher()->create_datawriter(topic, fdds::DATAWRITER_QOS_DEFAULT)
                           : dds_.publisher()->create_datawriter_with_profile(topic, st.qos);
  if (writer_ == nullptr)
    throw RuntimeError(st.where.str() + ": " + ctx_.name() + ": Fast DDS could not create the status writer");
}

void StatusPublisher::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void StatusPublisher::publish() {
  if (writer_ == nullptr) return;
  msg::ComponentStatus s;
  // The process's switch and load requests refused (the same in every component's sample).
  s.refused_requests(guard_.count());
  s.refused_request(printable(guard_.latest(), msg::REASON_LENGTH).substr(0, msg::REASON_LENGTH).c_str());
  for (const auto& in : instances_) {
    const ComponentReport r = reportOf(ctx_, *in);
    s.stamp().cycle(r.last_cycle);
    s.stamp().time(in->stats.last_time.load(std::memory_order_relaxed));
    s.name(r.name.c_str());
    s.component_type(r.type.c_str());
    s.process(r.process.c_str());
    switch (r.state) {
      case LifecycleState::kUnconfigured:
        s.state(msg::COMPONENT_UNCONFIGURED);
        break;
      case LifecycleState::kInactive:
        s.state(msg::COMPONENT_INACTIVE);
        break;
      case LifecycleState::kActive:
        s.state(msg::COMPONENT_ACTIVE);
        break;
      case LifecycleState::kFinished:
        s.state(msg::COMPONENT_FINISHED);
        break;
      case LifecycleState::kError:
        s.state(msg::COMPONENT_ERROR);
        break;
    }
    s.state_since_cycle(in->stats.state_since_cycle.load(std::memory_order_relaxed));
    s.activations(static_cast<std::uint32_t>(r.activations));
    s.cycles(r.cycles);
    s.exec_time_median(r.exec_median);
    s.exec_time_p99(r.exec_p99);
    s.exec_time_max(r.exec_max);
    s.jitter_median(r.jitter_median);
    s.jitter_p99(r.jitter_p99);
    s.jitter_max(r.jitter_max);
    s.deadline_misses(r.deadline_misses);
    s.missed_cycles(r.missed_cycles);
    s.update_errors(r.update_errors);
    s.write_failures(r.write_failures);
    s.foreign_samples(r.foreign_samples);
    bool ok = false;
    try {  // (an interprocess lock timeout after a reader's process died: see DdsWriter::write)
      ok = writer_->write(&s, fdds::HANDLE_NIL) == ReturnCode_t::RETCODE_OK;
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok)
      ctx_.log << "singularis: warning: process '" << ctx_.process->name << "': the status of '" << r.name
          << "' could not be written\n";
  }
}

void StatusPublisher::start() {
  if (writer_ == nullptr) return;
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto period = std::chrono::duration<double>(ctx_.d.status.period);
    while (!cv_.wait_for(lock, period, [this] { return stop_; })) {
      lock.unlock();
      publish();
      lock.lock();
    }
  });
}

}  // namespace singularis::framework::rt
