#include "barrier.hpp"

#include "singularis/framework/shm_cleanup.hpp"
#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <thread>

namespace singularis::framework::rt {

namespace {
constexpr const char* kProcessTopic = "singularis/processes";
constexpr const char* kHeartbeatTopic = "singularis/heartbeat";

std::string milliseconds(std::int64_t ns) { return std::to_string((ns + 500000) / 1000000) + " ms"; }
}  // namespace

void ProcessBarrier::create(const GuidPrefix& data_participant) {
  own_participant_ = data_participant;
  ready_claims_[ctx_.process->name] = data_participant;
  if (ctx_.d.processes.size() < 2) return;
  // Framework-internal and not on the real-time path, so the QoS is fixed here. States: every
  // process's latest state reaches every other process whenever it joins (reliable,
  // transient-local). Heartbeats: only the newest matters, a lost one is never repeated.
  ParticipantOptions po;
  po.name = "singularis/" + ctx_.d.name + "/" + ctx_.process->name + "/supervision";
  po.profile = ctx_.process->participant_profile;
  po.udp_only = true;
  po.properties = ctx_.participantProperties();
  po.context = ctx_.process->where.str() + ": " + ctx_.name();
  try {
    participant_ = std::make_unique<DdsParticipant>(ctx_.domain, po);
  } catch (const DdsSetupError& e) {
    throw RuntimeError(std::string(e.what()) + " (the supervision participant)");
  }
  fdds::Topic* topic = participant_->topic(kProcessTopic, TopicTraits<msg::ProcessState>::type());
  fdds::Topic* beats = participant_->topic(kHeartbeatTopic, TopicTraits<msg::ProcessState>::type());
  fdds::DataWriterQos wq = participant_->publisher()->get_default_datawriter_qos();
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  wq.data_sharing().off();
  fdds::DataReaderQos rq = participant_->subscriber()->get_default_datareader_qos();
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 64;
  rq.data_sharing().off();
  fdds::DataWriterQos bwq = wq;
  bwq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  bwq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataReaderQos brq = rq;
  brq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  brq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  writer_ = participant_->publisher()->create_datawriter(topic, wq);
  reader_ = participant_->subscriber()->create_datareader(topic, rq);
  beat_writer_ = participant_->publisher()->create_datawriter(beats, bwq);
  beat_reader_ = participant_->subscriber()->create_datareader(beats, brq);
  if (writer_ == nullptr || reader_ == nullptr || beat_writer_ == nullptr || beat_reader_ == nullptr)
    throw RuntimeError("process '" + ctx_.process->name +
                       "': Fast DDS could not create the process-state or heartbeat writer or reader");
  thread_ = std::thread([this] { supervise(); });
}

void ProcessBarrier::publish(std::uint16_t state, std::int64_t epoch, const std::string& reason) {
  if (writer_ == nullptr) return;
  state_.store(state);
  msg::ProcessState s;
  s.deployment(ctx_.d.name.c_str());
  s.process(ctx_.process->name.c_str());
  s.state(state);
  s.epoch_ns(epoch);
  s.reason(reason.c_str());
  std::copy(own_participant_.begin(), own_participant_.end(), s.participant().begin());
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
  auto republish = std::chrono::steady_clock::now();
  while (true) {
    // Said again every 100 ms until every process is ready: with DDS Security a peer that matched
    // this writer before it had the writer's keys drops the sample ("No key material yet"), and
    // the repair waits for the writer's next heartbeat (3 s). (Keep last 1: a repeat is harmless.)
    if (std::chrono::steady_clock::now() - republish > std::chrono::milliseconds(100)) {
      publish(msg::PROCESS_READY, proposal, "");
      republish = std::chrono::steady_clock::now();
    }
    pollStarting();
    std::string missing;
    {
      // Ready, and heard from: its heartbeats reach this process (their endpoints have matched),
      // so that the lease can hold from the first cycle on.
      // And its data participant known (trust.hpp): the one it announced READY, or, if this
      // process saw only its RUNNING, the one announced RUNNING; either way the one its heartbeats
      // name (not a ghost, the last state of a killed copy, which no longer beats, nor a READY
      // that another program wrote for it).
      std::lock_guard<std::mutex> lock(mutex_);
      peers_.clear();
      for (const ProcessSpec& p : ctx_.d.processes) {
        bool known = &p == ctx_.process;
        if (!known) {
          const auto r = ready_claims_.find(p.name);
          const auto n = running_claims_.find(p.name);
          const auto b = beating_.find(p.name);
          if (r != ready_claims_.end() && b != beating_.end() && b->second == r->second) {
            peers_.push_back(r->second);
            known = true;
          } else if (r == ready_claims_.end() && n != running_claims_.end() && b != beating_.end() &&
                     b->second == n->second) {
            peers_.push_back(n->second);
            known = true;
          }
        }
        if (ready_.count(p.name) == 0 || !known || (&p != ctx_.process && heard_.count(p.name) == 0))
          missing += (missing.empty() ? "" : ", ") + p.name;
      }
    }
    if (missing.empty()) break;
    if (std::chrono::steady_clock::now() > deadline)
      throw RuntimeError("process '" + ctx_.process->name + "': processes " + missing +
                         " of the deployment did not become ready within " + std::to_string(timeout) +
                         " s (started? on domain " + std::to_string(ctx_.domain) + "?)");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // The second round: this process has seen every one ready; it goes on once every one has said
  // the same (or runs already), with an epoch proposed now, so that cycle 0 is ahead of all of
  // them however long the first round took for the slowest.
  const std::int64_t second = monotonicNs() + 200000000LL;
  synced_[ctx_.process->name] = second;
  publish(msg::PROCESS_SYNCED, second, "");
  republish = std::chrono::steady_clock::now();
  while (true) {
    if (std::chrono::steady_clock::now() - republish > std::chrono::milliseconds(100)) {
      publish(msg::PROCESS_SYNCED, second, "");
      republish = std::chrono::steady_clock::now();
    }
    pollStarting();
    std::string missing;
    for (const ProcessSpec& p : ctx_.d.processes)
      if (synced_.count(p.name) == 0) missing += (missing.empty() ? "" : ", ") + p.name;
    if (missing.empty()) break;
    if (std::chrono::steady_clock::now() > deadline)
      throw RuntimeError("process '" + ctx_.process->name + "': processes " + missing +
                         " of the deployment did not see every process ready within " + std::to_string(timeout) +
                         " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::int64_t epoch = 0;
  for (const auto& r : ready_) epoch = std::max(epoch, r.second);
  for (const auto& r : synced_) epoch = std::max(epoch, r.second);
  armed_.store(true);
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
    GuidPrefix claimed{};
    std::copy(s.participant().begin(), s.participant().end(), claimed.begin());
    if (claimed != GuidPrefix{} && s.state() == msg::PROCESS_RUNNING) running_claims_[name] = claimed;
    // (SYNCED says READY too: a process that joins late reads only the newest state of each.)
    const bool ready = s.state() == msg::PROCESS_READY || s.state() == msg::PROCESS_SYNCED;
    if (claimed != GuidPrefix{} && ready) {
      const auto [it, first] = ready_claims_.emplace(name, claimed);
      if (!first && it->second != claimed)
        throw RuntimeError("process '" + ctx_.process->name + "': two participants claim process '" + name +
                           "' of deployment '" + ctx_.d.name + "' (" + guidText(it->second.data(), it->second.size()) +
                           " and " + guidText(claimed.data(), claimed.size()) +
                           "): is another copy of the deployment running on domain " + std::to_string(ctx_.domain) +
                           "?");
    }
    if (ready || s.state() == msg::PROCESS_RUNNING) {
      std::int64_t& e = ready_[name];
      e = std::max(e, s.epoch_ns());
    }
    if (s.state() == msg::PROCESS_SYNCED || s.state() == msg::PROCESS_RUNNING) {
      std::int64_t& e = synced_[name];
      e = std::max(e, s.epoch_ns());
    } else if (name != ctx_.process->name && s.state() == msg::PROCESS_FAILED) {
      // (It may have started and failed in its first cycle, before this process was ready: the
      // same words as a failure found while running, so that every follower names it alike.)
      throw RuntimeError("process '" + name + "' failed while process '" + ctx_.process->name +
                         "' was starting: " + s.reason().to_string());
    }
  }
}

std::vector<long> ProcessBarrier::ownScheduledThreads() const {
  const long id = thread_id_.load();
  return id != 0 ? std::vector<long>{id} : std::vector<long>{};
}

std::optional<Runtime::WaitResult> ProcessBarrier::poll(std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (outcome_) reason = outcome_reason_;
  return outcome_;
}

void ProcessBarrier::release() {
  quit_.store(true);
  if (thread_.joinable()) thread_.join();
  writer_ = nullptr;
  reader_ = nullptr;
  beat_writer_ = nullptr;
  beat_reader_ = nullptr;
  participant_.reset();
}

// Called with mutex_ held.
void ProcessBarrier::setOutcome(Runtime::WaitResult r, const std::string& reason) {
  if (outcome_) return;  // the first finding is the cause; what follows from it is not news
  outcome_ = r;
  outcome_reason_ = reason;
}

void ProcessBarrier::takeStates(std::map<std::string, bool>& gone) {
  msg::ProcessState s;
  fdds::SampleInfo info;
  while (reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || s.deployment().to_string() != ctx_.d.name) continue;
    const std::string name = s.process().to_string();
    if (name == ctx_.process->name) continue;
    if (s.state() == msg::PROCESS_FAILED) {
      gone[name] = true;
      setOutcome(Runtime::WaitResult::kPeerFailed, "process '" + name + "' failed: " + s.reason().to_string());
    } else if (s.state() == msg::PROCESS_STOPPING) {
      gone[name] = true;
      setOutcome(Runtime::WaitResult::kPeerStopped, "process '" + name + "' stopped");
    }
  }
}

void ProcessBarrier::supervise() {
  // Above the process's own real-time priority, if it has one: it still runs when the process's
  // other threads are starved (a Fast DDS 2.9 listener that spins at the process's priority after
  // a peer's death), and ends the process when it has not stopped within stop_timeout of a
  // finding (best effort: without the privilege it keeps the inherited policy). Only this
  // thread: the supervision participant's own Fast DDS threads, created at the highest priority
  // too, spun there and starved the process at its start (two of them on two cores).
  // (From the process's <scheduling>, not from the creating thread: a process runs its start under
  // the normal scheduler and raises its policy once its endpoints have matched, scheduling.hpp;
  // the id first, so that the raise leaves this thread alone whenever it comes.)
  {
    thread_id_.store(static_cast<long>(syscall(SYS_gettid)));
    const std::optional<SchedulingSpec>& ps = ctx_.process->scheduling;
    if (ps && ps->priority > 0 && (ps->policy == "fifo" || ps->policy == "rr")) {
      sched_param sp{};
      sp.sched_priority = sched_get_priority_max(SCHED_FIFO);
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
  }
  // The lockstep settle (at most 2 s) and stop() itself.
  const std::int64_t stop_bound = static_cast<std::int64_t>((ctx_.d.stop_timeout + 2.0) * 1e9);
  // The start: matching and the barrier take at most a match timeout each, and a failed start
  // stops within stop_timeout. A process still not started after that has a starved or hung
  // main thread (at FIFO 80, a Fast DDS thread of its priority that spins from the start was
  // seen 1 start in 40): it says so and ends instead of hanging unseen.
  const double start_s = 2.0 * ctx_.matchTimeout() + ctx_.d.stop_timeout + 2.0;
  const std::int64_t created = monotonicNs();
  std::int64_t found_at = 0;
  const std::int64_t lease = static_cast<std::int64_t>(ctx_.d.livelinessLease() * 1e9 + 0.5);
  // A heartbeat every lease/5, and at least every 50 ms: the loop also watches the start and the
  // stop bounds, and quits on quit_ within a tick (a long lease must not make it sleep long).
  const std::int64_t tick = std::clamp<std::int64_t>(lease / 5, 1000000, 50000000);
  std::map<std::string, bool> gone;  // peers that said they stop: no longer expected to beat
  // Heartbeats go out from create() on; the lease holds once arrive() has heard every peer. Every
  // peer is given a whole lease from then, and again after this process was not running itself
  // (what it did not hear then says nothing about the peers).
  std::int64_t since = 0;
  msg::ProcessState beat;
  beat.deployment(ctx_.d.name.c_str());
  beat.process(ctx_.process->name.c_str());
  std::copy(own_participant_.begin(), own_participant_.end(), beat.participant().begin());
  msg::ProcessState in;
  fdds::SampleInfo info;
  std::int64_t next = monotonicNs();
  while (!quit_.load()) {
    next += tick;
    const timespec at{static_cast<time_t>(next / 1000000000LL), static_cast<long>(next % 1000000000LL)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr);
    const std::int64_t now = monotonicNs();
    std::lock_guard<std::mutex> lock(mutex_);
    // Woken this late, the peers heard nothing from this process for tick + that: longer than the
    // lease means this process was not running (time spent inside the loop below does not count:
    // that is the middleware's, and it runs on UDP alone).
    const bool armed = armed_.load();
    if (armed && since == 0) since = now;
    if (armed && now - next > lease - tick) {
      setOutcome(Runtime::WaitResult::kError,
                 "process '" + ctx_.process->name + "' was not running for " + milliseconds(now - next + tick) +
                     ", longer than the deployment's liveliness lease of " + milliseconds(lease) +
                     " (stopped or starved): the other processes will have declared it failed");
      since = now;
    }
    if (next < now - tick) next = now;  // no burst of heartbeats to catch up after a stall
    beat.state(state_.load());
    beat_writer_->write(&beat, fdds::HANDLE_NIL);
    while (beat_reader_->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data && in.deployment().to_string() == ctx_.d.name) {
        const std::string name = in.process().to_string();
        heard_[name] = now;
        GuidPrefix& b = beating_[name];
        std::copy(in.participant().begin(), in.participant().end(), b.begin());
      }
    if (outcome_ && found_at == 0) found_at = now;
    if (found_at != 0 && now - found_at > stop_bound) {
      std::fprintf(stderr, "singularis: process '%s' did not stop within %.3g s of: %s; exiting without cleanup\n",
                   ctx_.process->name.c_str(), ctx_.d.stop_timeout + 2.0, outcome_reason_.c_str());
      removeShmBeforeForcedExit();
      std::_Exit(1);
    }
    if (!armed && !outcome_ && now - created > static_cast<std::int64_t>(start_s * 1e9)) {
      std::fprintf(stderr, "singularis: process '%s' did not start within %.3g s (twice the match timeout plus "
                   "stop_timeout): its start is starved or hung; exiting without cleanup\n",
                   ctx_.process->name.c_str(), start_s);
      removeShmBeforeForcedExit();
      std::_Exit(1);
    }
    if (!armed) continue;  // states are the start thread's until arrive() (pollStarting)
    // Stopped in the middle of this pass (after the wake-up check): what arrived meanwhile, a peer
    // declaring this process failed among it, must not be read before this process's own news.
    const std::int64_t later = monotonicNs();
    if (later - now > lease - tick) {
      setOutcome(Runtime::WaitResult::kError,
                 "process '" + ctx_.process->name + "' was not running for " + milliseconds(later - now + tick) +
                     ", longer than the deployment's liveliness lease of " + milliseconds(lease) +
                     " (stopped or starved): the other processes will have declared it failed");
      since = later;
      continue;
    }
    takeStates(gone);
    for (const ProcessSpec& p : ctx_.d.processes) {
      if (&p == ctx_.process || gone.count(p.name) != 0) continue;
      const auto h = heard_.find(p.name);
      const std::int64_t last = std::max(since, h != heard_.end() ? h->second : since);
      if (now - last > lease) {
        setOutcome(Runtime::WaitResult::kPeerFailed,
                   "process '" + p.name + "' was not heard from for " + milliseconds(now - last) +
                       " (the deployment's liveliness lease is " + milliseconds(lease) +
                       "): it died, was stopped or is unreachable");
        gone[p.name] = true;
      }
    }
  }
}

}  // namespace singularis::framework::rt
