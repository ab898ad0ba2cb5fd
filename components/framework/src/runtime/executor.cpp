#include "executor.hpp"

#include "switch_groups.hpp"

#include "singularis/framework/scheduling.hpp"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>

namespace singularis::framework::rt {

using detail::ComponentAccess;
using detail::PortAccess;

namespace {

void sleepUntil(std::int64_t target_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(target_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(target_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

// Takes every sample each reader holds, until none remain, into the ports' rings. Returns true if
// a lossless input left samples in its reader (its ring is full of cycles not yet run). A reader of
// a topic the deployment writes takes each sample into the port's spare slot first: one from a
// writer outside the deployment is counted and dropped there (trust.hpp), without touching the ring.
bool Executor::drain(Instance& in) noexcept {
  bool left = false;
  fdds::SampleInfo info;
  for (DdsReader& r : in.readers) {
    // In lockstep no cycle may be dropped: a data trigger's inputs never overwrite a cycle not yet run.
    bool trigger_input = false;
    for (const InputBase* t : in.trigger_inputs) trigger_input = trigger_input || t == r.port;
    const bool hold_back = in.spec->trigger.kind == TriggerSpec::Kind::kData && trigger_input &&
                           (r.port->options().lossless || ctx_.d.time_mode == TimeMode::kLockstep);
    while (true) {
      if (hold_back && PortAccess::nextSlotPending(*r.port, in.has_last, in.last_cycle)) {
        left = true;
        break;
      }
      void* slot = r.trusted != nullptr ? PortAccess::spareSlot(*r.port) : PortAccess::nextSlot(*r.port);
      // (Fast DDS 2.9 may throw from a data-sharing take when the writer's process died holding
      // the segment's lock, see DdsWriter::write: nothing more can be taken from it then.)
      ReturnCode_t rc = ReturnCode_t::RETCODE_ERROR;
      try {
        rc = r.reader->take_next_sample(slot, &info);
      } catch (...) {
        rc = ReturnCode_t::RETCODE_ERROR;
      }
      if (rc != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) {  // a state change (no writer left): the slot's contents are no longer a sample
        if (r.trusted == nullptr) PortAccess::discardNext(*r.port);
        continue;
      }
      if (r.trusted != nullptr) {
        if (!r.trusted->trusts(info.publication_handle)) {
          if (r.port->foreignSamples() == 0) {
            const std::uint8_t* guid = info.publication_handle.value;
            std::copy(guid, guid + r.first_foreign.size(), r.first_foreign.begin());
          }
          PortAccess::refuse(*r.port);
          continue;
        }
        PortAccess::acceptSpare(*r.port);
      }
      const std::int64_t src = static_cast<std::int64_t>(info.source_timestamp.seconds()) * 1000000000LL +
                               static_cast<std::int64_t>(info.source_timestamp.nanosec());
      PortAccess::commit(*r.port, src);
    }
  }
  return left;
}

void Executor::applyPending(Instance& in, std::uint64_t cycle) {
  const int p = in.pending.load(std::memory_order_acquire);
  if (p == kNone || cycle < in.pending_cycle.load(std::memory_order_relaxed)) return;
  const LifecycleState s = in.state.load();
  if (p == kActivate && s == LifecycleState::kInactive) activate(in, cycle);
  if (p == kDeactivate && (s == LifecycleState::kActive || s == LifecycleState::kFinished)) deactivate(in, cycle);
  in.pending.store(kNone, std::memory_order_release);
}

// Runs one cycle (inputs already selected). Returns the update's end time.
std::int64_t Executor::runCycle(Instance& in, std::uint64_t cycle, double time, std::int64_t start_ns, std::int64_t jitter_ns) {
  if (in.group != nullptr) SwitchCoordinator::decide(in, cycle);
  applyPending(in, cycle);
  std::int64_t end_ns = start_ns;
  if (ctx_.stop_time > 0.0 && time >= ctx_.stop_time - 1e-9 &&
      in.state.load(std::memory_order_relaxed) == LifecycleState::kActive) {
    // The deployment's duration is over: cycles at or after it are not run.
    in.stats.state_since_cycle.store(cycle, std::memory_order_relaxed);
    in.state.store(LifecycleState::kFinished);
  }
  if (in.state.load(std::memory_order_relaxed) == LifecycleState::kActive) {
    const CycleInfo info{cycle, time, start_ns};
    ComponentAccess::setCycle(*in.comp, info);
    if (in.take_over) {
      in.take_over = false;
      in.comp->onTakeOver(info);
    }
    const UpdateCode code = in.comp->update(info);
    end_ns = monotonicNs();
    const std::int64_t exec = end_ns - start_ns;
    in.stats.exec_time.record(exec);
    in.stats.jitter.record(jitter_ns);
    ComponentStats::bump(in.stats.cycles);
    in.stats.last_cycle.store(cycle, std::memory_order_relaxed);
    in.stats.last_time.store(time, std::memory_order_relaxed);
    if (in.deadline_ns > 0 && exec > in.deadline_ns) ComponentStats::bump(in.stats.deadline_misses);
    if (code == UpdateCode::kError) {
      ComponentStats::bump(in.stats.update_errors);
      std::string e = "update() returned an error at cycle " + std::to_string(cycle);
      if (const char* why = in.comp->errorText(); why != nullptr && why[0] != '\0') e += ": " + std::string(why);
      for (const auto& w : in.writers)
        if (w->lastFailure()[0] != '\0') e += "; port '" + (w->binding != nullptr ? w->binding->port : std::string("?")) + "': " + w->lastFailure();
      enterError(in, e);
    } else if (code == UpdateCode::kFinished) {
      in.stats.state_since_cycle.store(cycle, std::memory_order_relaxed);
      in.state.store(LifecycleState::kFinished);
    }
  }
  for (InputBase* p : in.inputs) PortAccess::consumed(*p);
  return end_ns;
}

// One pass of a data-triggered component: takes what its readers hold and runs every cycle that
// is complete, in order. `ran`: a cycle ran; `left`: a lossless input left samples in a reader.
Executor::Pass Executor::pass(Instance& in) noexcept {
  Pass p;
  p.left = drain(in);
  // Realtime, inputs that may lose samples: a component that fell behind (a late wake-up, a
  // loaded machine) runs the newest complete cycle and skips the older ones (counted as missed):
  // their results would reach the plant too late to be used, and running them would keep it
  // behind (an incoming switch-group member would then send its first commands late). Lossless
  // inputs (observers that must see every cycle) and lockstep run every cycle in order.
  while (true) {
    const auto c = PortAccess::completeCycle(in.trigger_inputs.begin(), in.trigger_inputs.end(), in.has_last,
                                             in.last_cycle, in.latest_only);
    if (!c) break;
    // Missed: cycles after the first one it ran (a resync before that only moves the start).
    if (in.has_run && *c > in.last_cycle + 1) ComponentStats::bump(in.stats.missed_cycles, *c - in.last_cycle - 1);
    std::int64_t source_ns = 0;
    for (InputBase* port : in.inputs) {
      bool trigger = false;
      for (InputBase* t : in.trigger_inputs) trigger = trigger || t == port;
      if (trigger) {
        PortAccess::selectCycle(*port, *c);
        source_ns = std::max(source_ns, PortAccess::selectedSourceNs(*port));
      } else {
        PortAccess::selectNewest(*port);
      }
    }
    const std::int64_t start = monotonicNs();
    const std::int64_t jitter = source_ns > 0 ? realtimeNs() - source_ns : 0;
    runCycle(in, *c, in.trigger_inputs.front()->time(), start, jitter);
    in.has_last = true;
    in.has_run = true;
    in.last_cycle = *c;
    p.ran = true;
  }
  if (!p.ran && resync(in)) p.ran = true;  // progress: the caller drains again at once
  return p;
}

// No cycle is complete. Each trigger input receives its cycles in increasing order (one writer,
// or the members of a switch group one after the other), so no cycle below the smallest of the
// trigger inputs' newest cycles can complete any more: where one input holds such a cycle,
// another has passed it without a sample (lost before it reached the ring: a component that fell
// behind its KEEP_LAST readers, typically an inactive switch-group member on a loaded machine).
// Held for ever, such cycles would fill the rings and, with the hold-back of lossless inputs,
// stop the component for good. Moves the component past them (counted as missed). Returns true
// if it moved.
bool Executor::resync(Instance& in) noexcept {
  if (in.trigger_inputs.size() < 2) return false;
  std::uint64_t m = UINT64_MAX;
  for (const InputBase* t : in.trigger_inputs) {
    if (t->received() == 0) return false;
    m = std::min(m, PortAccess::newestCycle(*t));
  }
  if (m == 0 || (in.has_last && m - 1 <= in.last_cycle)) return false;
  if (in.has_run) ComponentStats::bump(in.stats.missed_cycles, m - 1 - in.last_cycle);
  in.has_last = true;
  in.last_cycle = m - 1;
  return true;
}

void Executor::runData(Instance& in) {
  fdds::ConditionSeq active;
  active.reserve(in.readers.size() + 1);
  const eprosima::fastrtps::Duration_t timeout(0, 100000000u);
  while (!in.stop.load(std::memory_order_relaxed)) {
    const Pass p = pass(in);
    if (in.stop.load(std::memory_order_relaxed)) break;
    // Samples left in a reader are taken at once, without waiting for a new arrival.
    if (p.left && p.ran) continue;
    if (p.left) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    in.waitset.wait(active, timeout);
  }
}

void Executor::adoptLoaded() {
  Instance* in = adopt_.load(std::memory_order_acquire);
  if (in == nullptr) return;
  for (const auto& f : in->adopt_feeds) f.first->local.push_back(f.second);
  for (const DdsReader& r : in->readers) shared_waitset_.attach_condition(r.reader->get_statuscondition());
  shared_.push_back(in);
  shared_wake_.set_trigger_value(false);
  adopt_.store(nullptr, std::memory_order_release);
}

void Executor::runShared() {
  fdds::ConditionSeq active;
  const eprosima::fastrtps::Duration_t timeout(0, 100000000u);
  while (!shared_.front()->stop.load(std::memory_order_relaxed)) {
    adoptLoaded();
    bool ran = false, left = false;
    for (Instance* in : shared_) {
      const Pass p = pass(*in);
      ran = ran || p.ran;
      left = left || p.left;
    }
    if (shared_.front()->stop.load(std::memory_order_relaxed)) break;
    if (ran) continue;
    if (left) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    shared_waitset_.wait(active, timeout);
  }
}

void Executor::runPeriodic(Instance& in) {
  const std::int64_t period = in.period_ns;
  std::int64_t now = monotonicNs();
  std::uint64_t k = now <= epoch_ns_ ? 0 : static_cast<std::uint64_t>((now - epoch_ns_ + period - 1) / period);
  while (!in.stop.load(std::memory_order_relaxed)) {
    const std::int64_t target = epoch_ns_ + static_cast<std::int64_t>(k) * period;
    // Sleep in slices so that stop() is honoured within 50 ms even for long periods.
    while (!in.stop.load(std::memory_order_relaxed)) {
      now = monotonicNs();
      if (now >= target) break;
      sleepUntil(std::min<std::int64_t>(target, now + 50000000LL));
    }
    if (in.stop.load(std::memory_order_relaxed)) break;
    const std::int64_t start = monotonicNs();
    drain(in);
    for (InputBase* p : in.inputs) PortAccess::selectNewest(*p);
    const double time = static_cast<double>(k) * static_cast<double>(period) * 1e-9;
    const std::int64_t end = runCycle(in, k, time, start, start - target);
    // Without an explicit deadline (checked in runCycle), the deadline is the next period's start.
    if (in.deadline_ns == 0 && end > target + period) ComponentStats::bump(in.stats.deadline_misses);
    // Skip the periods an overrun has made impossible; cycle k stays at time k * period.
    std::uint64_t next = k + 1;
    const std::int64_t late = monotonicNs() - (epoch_ns_ + static_cast<std::int64_t>(next) * period);
    if (late >= period) {
      const std::uint64_t skip = static_cast<std::uint64_t>(late / period);
      ComponentStats::bump(in.stats.missed_cycles, skip);
      next += skip;
    }
    k = next;
  }
}

// Starts the component's own thread; the future gives the scheduling problems ("" if none).
std::future<std::string> Executor::startThread(Instance* in) {
  auto promise = std::make_shared<std::promise<std::string>>();
  std::future<std::string> ready = promise->get_future();
  in->thread = std::thread([this, in, promise] {
    promise->set_value(applyScheduling(*in));
    if (in->spec->trigger.kind == TriggerSpec::Kind::kPeriodic)
      runPeriodic(*in);
    else
      runData(*in);
  });
  const std::string name = in->spec->name.substr(0, 15);
  pthread_setname_np(in->thread.native_handle(), name.c_str());
  return ready;
}

std::string Executor::applyScheduling(const Instance& in) {
  return in.spec->scheduling ? applyThreadScheduling(*in.spec->scheduling) : std::string();
}

void Executor::start() {
  std::vector<std::future<std::string>> ready;
  std::vector<Instance*> ready_of;
  for (auto& inp : instances_) {
    Instance* in = inp.get();
    if (runsOnSharedExecutor(*ctx_.process, *in->spec)) {
      shared_.push_back(in);
      continue;
    }
    ready.push_back(startThread(in));
    ready_of.push_back(in);
  }
  if (!shared_.empty()) {
    // Room for loaded components (adoptLoaded allocates nothing on the executor thread).
    shared_.reserve(kMaxInstances);
    for (auto& out : instances_)
      for (auto& w : out->writers) w->local.reserve(w->local.size() + 16);
    shared_running_ = true;
    for (Instance* in : shared_)
      for (const DdsReader& r : in->readers) shared_waitset_.attach_condition(r.reader->get_statuscondition());
    shared_waitset_.attach_condition(shared_wake_);
    shared_attached_ = true;
    shared_thread_ = std::thread([this] { runShared(); });
    pthread_setname_np(shared_thread_.native_handle(), "executor");
  }
  ctx_.running = true;
  std::string problems;
  for (std::size_t i = 0; i < ready.size(); ++i) {
    const std::string p = ready[i].get();
    if (!p.empty())
      problems += "\n  " + ready_of[i]->spec->scheduling->where.str() + ": " + who(ctx_, *ready_of[i]) + ": " + p;
  }
  if (!problems.empty()) {
    if (ctx_.opt.strict_scheduling) throw RuntimeError(ctx_.name() + ": the machine refused the scheduling:" + problems);
    ctx_.log << "singularis: warning: " << ctx_.name() << ": the machine refused the scheduling (running without it):"
             << problems << "\n";
  }
}

void Executor::stop() {
  for (auto& in : instances_) {
    in->stop.store(true);
    in->wake.set_trigger_value(true);
  }
  shared_wake_.set_trigger_value(true);
  for (auto& in : instances_)
    if (in->thread.joinable()) in->thread.join();
  if (shared_thread_.joinable()) shared_thread_.join();
  ctx_.running = false;
  if (shared_attached_) {
    for (Instance* in : shared_)
      for (const DdsReader& r : in->readers) shared_waitset_.detach_condition(r.reader->get_statuscondition());
    shared_waitset_.detach_condition(shared_wake_);
    shared_attached_ = false;
  }
  shared_.clear();
  shared_running_ = false;
  shared_wake_.set_trigger_value(false);
}

void Executor::adopt(Instance* in) {
  adopt_.store(in, std::memory_order_release);
  shared_wake_.set_trigger_value(true);
  while (adopt_.load(std::memory_order_acquire) != nullptr && !ctx_.stopping.load())
    std::this_thread::sleep_for(std::chrono::microseconds(100));
}

std::string Executor::startLoaded(Instance* in) { return startThread(in).get(); }

}  // namespace singularis::framework::rt
