// Helpers shared by the framework benchmarks: clocks, quantiles, a raw Fast DDS endpoint set that
// uses the deployment's own profiles, and a WaitSet-driven reader loop like the runtime's data
// trigger (drain with take_next_sample until none remain, then wait on data-available).
#pragma once

#include "singularis/framework/participant.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace bench {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

inline std::int64_t monotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

inline void sleepUntilNs(std::int64_t target_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(target_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(target_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// SCHED_FIFO at `priority` for the calling thread (0: leave it). Returns an error text or "".
inline std::string setFifo(int priority) {
  if (priority <= 0) return {};
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  return rc == 0 ? std::string() : std::string("SCHED_FIFO ") + std::to_string(priority) + ": " + std::strerror(rc);
}

// Quantiles of a copy of `v` (ns). q in [0, 1]; nearest rank.
struct Summary {
  std::size_t n = 0;
  double p50 = 0, p99 = 0, max = 0, mean = 0;
};
inline Summary summarize(std::vector<std::int64_t> v) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    std::size_t i = static_cast<std::size_t>(q * static_cast<double>(v.size()));
    return static_cast<double>(v[std::min(i, v.size() - 1)]);
  };
  s.p50 = rank(0.5);
  s.p99 = rank(0.99);
  s.max = static_cast<double>(v.back());
  double sum = 0;
  for (std::int64_t x : v) sum += static_cast<double>(x);
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

// One participant (a profile of the deployment's files, already loaded by the validator), one
// publisher, one subscriber; topics, writers and readers created with the same profile names the
// deployment uses. Everything is deleted in the destructor (framework::DdsParticipant).
class RawDds {
 public:
  RawDds(int domain, const std::string& participant_profile)
      : dds_(domain, options(participant_profile)), participant_(dds_.get()), publisher_(dds_.publisher()),
        subscriber_(dds_.subscriber()) {}
  RawDds(const RawDds&) = delete;
  RawDds& operator=(const RawDds&) = delete;

  template <class PubSubType>
  fdds::Topic* topic(const std::string& name) {
    fdds::TypeSupport support(new PubSubType());
    const std::string type_name = support.get_type_name();
    if (participant_->find_type(type_name).empty() && support.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("raw: cannot register type " + type_name);
    fdds::Topic* t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("raw: cannot create topic " + name);
    return t;
  }
  fdds::DataWriter* writer(fdds::Topic* t, const std::string& profile) {
    fdds::DataWriter* w = publisher_->create_datawriter_with_profile(t, profile, nullptr, fdds::StatusMask::none());
    if (w == nullptr) throw std::runtime_error("raw: cannot create writer with profile " + profile);
    return w;
  }
  fdds::DataReader* reader(fdds::Topic* t, const std::string& profile) {
    fdds::DataReader* r = subscriber_->create_datareader_with_profile(t, profile, nullptr, fdds::StatusMask::none());
    if (r == nullptr) throw std::runtime_error("raw: cannot create reader with profile " + profile);
    return r;
  }

 private:
  static singularis::framework::ParticipantOptions options(const std::string& profile) {
    singularis::framework::ParticipantOptions o;
    o.profile = profile;
    o.context = "raw";
    return o;
  }

  singularis::framework::DdsParticipant dds_;  // deletes everything it contains
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

// Waits until `w` has matched at least one reader (or the timeout passes). Returns success.
inline bool waitWriterMatched(fdds::DataWriter* w, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  fdds::PublicationMatchedStatus st;
  while (std::chrono::steady_clock::now() < end) {
    if (w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}
inline bool waitReaderMatched(fdds::DataReader* r, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  fdds::SubscriptionMatchedStatus st;
  while (std::chrono::steady_clock::now() < end) {
    if (r->get_subscription_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// A thread that sleeps on a WaitSet (the reader's data-available condition and a stop guard), and
// on each wake-up takes every sample until none remain, calling on_sample(sample, now_ns) for each
// valid one: the same wake-up path as the runtime's data trigger.
template <class T>
class WaitSetReader {
 public:
  template <class F>
  WaitSetReader(fdds::DataReader* reader, int fifo_priority, F on_sample) : reader_(reader) {
    fdds::StatusCondition& c = reader_->get_statuscondition();
    c.set_enabled_statuses(fdds::StatusMask::data_available());
    waitset_.attach_condition(c);
    waitset_.attach_condition(stop_guard_);
    thread_ = std::thread([this, fifo_priority, on_sample]() mutable {
      sched_error = setFifo(fifo_priority);
      fdds::ConditionSeq active;
      active.reserve(2);
      const eprosima::fastrtps::Duration_t timeout(0, 100000000u);
      T sample{};
      fdds::SampleInfo info;
      while (!stop_.load(std::memory_order_relaxed)) {
        while (reader_->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
          if (info.valid_data) on_sample(sample, monotonicNs());
        }
        if (stop_.load(std::memory_order_relaxed)) break;
        waitset_.wait(active, timeout);
      }
    });
  }
  ~WaitSetReader() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    stop_ = true;
    stop_guard_.set_trigger_value(true);
    thread_.join();
    waitset_.detach_condition(stop_guard_);
    waitset_.detach_condition(reader_->get_statuscondition());
  }
  std::string sched_error;

 private:
  fdds::DataReader* reader_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition stop_guard_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace bench
