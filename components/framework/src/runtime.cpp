// The Runtime facade: owns one of each unit of the runtime (src/runtime/, in the dependency order
// of runtime/context.hpp) and wires them: start() and stop() call them in order, the queries read
// them. The units own their state; this file owns only the start/stop sequence, wait() and settle().
#include "singularis/framework/runtime.hpp"
#include "singularis/framework/security.hpp"

#include "singularis/framework/scheduling.hpp"

#include "runtime/barrier.hpp"
#include "runtime/context.hpp"
#include "runtime/dds_entities.hpp"
#include "runtime/executor.hpp"
#include "runtime/instance.hpp"
#include "runtime/loader.hpp"
#include "runtime/operators.hpp"
#include "runtime/service.hpp"
#include "runtime/status.hpp"
#include "runtime/switch_groups.hpp"

#include <chrono>
#include <sstream>
#include <thread>

namespace singularis::framework {

using rt::Instance;

struct Runtime::Impl {
  Impl(const Deployment& dep, ComponentRegistry& reg, RuntimeOptions o) : ctx(dep, reg, std::move(o)) {}

  rt::ProcessContext ctx;
  rt::InstanceList instances;  // declared, then loaded ones
  rt::DdsEntities dds{ctx};
  rt::SwitchCoordinator switches{ctx, instances};
  rt::Executor executor{ctx, instances};
  rt::ProcessBarrier barrier{ctx};
  rt::RequestGuard guard{ctx, dds.trusted(), dds.discovery()};
  rt::StatusPublisher status{ctx, dds, instances, guard};
  rt::Loader loader{ctx, instances, dds, switches, executor};
  rt::ControlService service{ctx, dds, switches, loader, guard};
  bool started = false;
  std::string wait_reason;
  // Why this process stops, when wait() found a failure (its own or a peer's): stop() tells the
  // other processes (PROCESS_FAILED with it) rather than announcing a clean stop.
  std::string failure;
  // Stall detection (lockstep), by wait().
  std::uint64_t stall_last_activity = 0;
  std::chrono::steady_clock::time_point stall_last_change{};

  std::uint64_t cyclesRun() const {
    std::uint64_t n = 0;
    for (const auto& in : instances) n += in->stats.cycles.load(std::memory_order_relaxed);
    return n;
  }

  void instantiate() {
    for (const ComponentSpec& spec : ctx.process->components)
      if (!instances.push_back(rt::makeInstance(ctx, spec)))
        throw RuntimeError(spec.where.str() + ": " + ctx.name() + " has more than " +
                           std::to_string(rt::kMaxInstances) + " components");
  }

  void configure() {
    for (auto& in : instances) {
      if (!rt::hook(*in, "onConfigure", [&] {
        in->comp->checkParameters();
        in->comp->onConfigure();
      }))
        throw RuntimeError(in->spec->where.str() + ": " + rt::who(ctx, *in) + " (type " + in->spec->type +
                           "): " + in->lastError());
      in->state.store(LifecycleState::kInactive);
    }
  }

  // The process's <scheduling>, before any DDS entity exists: every thread created afterwards (the
  // middleware's, the executor's, the components') inherits it.
  void scheduleProcess() {
    if (!ctx.process->scheduling) return;
    const SchedulingSpec& s = *ctx.process->scheduling;
    const std::string problems = applyProcessScheduling(s);
    if (problems.empty()) return;
    const std::string what = s.where.str() + ": " + ctx.name() + ": the machine refused the scheduling '" +
                             describeScheduling(s) + "': " + problems;
    if (ctx.opt.strict_scheduling) throw RuntimeError(what);
    ctx.log << "singularis: warning: " << what << " (running without it)\n";
  }

  void activateDeclared() {
    for (auto& in : instances) {
      if (!in->spec->start_active) continue;
      if (!rt::activate(*in, 0))
        throw RuntimeError(in->spec->where.str() + ": " + rt::who(ctx, *in) + " (type " + in->spec->type +
                           "): " + in->lastError());
    }
  }

  void shutdownComponents() {
    for (auto& in : instances) {
      if (!in->comp) continue;
      const LifecycleState s = in->state.load();
      if (s == LifecycleState::kActive || s == LifecycleState::kFinished)
        rt::deactivate(*in, in->stats.last_cycle.load());
      const LifecycleState t = in->state.load();
      if (t == LifecycleState::kInactive || t == LifecycleState::kError) {
        const bool was_error = t == LifecycleState::kError;
        if (rt::hook(*in, "onCleanup", [&] { in->comp->onCleanup(); }) && !was_error)
          in->state.store(LifecycleState::kUnconfigured);
      }
    }
  }
};

Runtime::Runtime(const Deployment& deployment, const std::string& process, ComponentRegistry& registry,
                 RuntimeOptions options)
    : impl_(std::make_unique<Impl>(deployment, registry, std::move(options))) {
  rt::ProcessContext& ctx = impl_->ctx;
  ctx.process = deployment.findProcess(process);
  if (ctx.process == nullptr) {
    std::string names;
    for (const ProcessSpec& p : deployment.processes) names += (names.empty() ? "" : ", ") + p.name;
    throw RuntimeError(deployment.file + ": no process '" + process + "' in the deployment; its processes: " + names);
  }
  ctx.domain = ctx.opt.domain ? *ctx.opt.domain : deployment.domain;
  const std::optional<double> duration = ctx.opt.duration ? ctx.opt.duration : deployment.duration;
  ctx.stop_time = duration ? *duration : 0.0;
}

Runtime::~Runtime() { stop(); }

void Runtime::start() {
  Impl& m = *impl_;
  if (m.started) return;
  // The keystore is checked before anything starts: Fast DDS would only log a refused file.
  if (m.ctx.d.security.enabled) {
    try {
      checkKeystore(m.ctx.d.security.path, processIdentity(m.ctx.process->name), &m.ctx.d);
    } catch (const SecurityError& e) {
      throw RuntimeError(m.ctx.d.security.where.str() + ": " + m.ctx.name() + ": " + e.what());
    }
  }
  m.started = true;
  try {
    m.scheduleProcess();
    m.loader.readRunningText();
    m.instantiate();
    m.switches.build();
    m.configure();
    m.dds.open();
    m.dds.connect(m.instances);
    m.status.create();
    m.service.create();
    m.barrier.create(m.dds.prefix());
    m.dds.advertiseTypes();  // before the match wait: a tool joining now learns them at once
    m.dds.waitForMatches(m.instances, [&m] { m.barrier.pollStarting(); });
    const std::int64_t shared_epoch = m.barrier.arrive(m.ctx.matchTimeout());
    // Who may write to the inputs: this process's participant and those the others announced.
    m.dds.trustParticipants(m.barrier.peerParticipants());
    m.executor.setEpoch(m.ctx.opt.epoch_ns > 0 ? m.ctx.opt.epoch_ns
                                               : (m.barrier.active() ? shared_epoch : rt::monotonicNs()));
    m.activateDeclared();
    m.executor.start();
    m.status.start();
    m.service.start();
    m.barrier.publish(msg::PROCESS_RUNNING, m.executor.epoch(), "");
  } catch (const std::exception& e) {
    m.barrier.publish(msg::PROCESS_FAILED, 0, e.what());
    stop();
    throw;
  }
}

void Runtime::stop() {
  Impl& m = *impl_;
  if (!m.started) return;
  m.ctx.stopping.store(true);
  m.service.stop();
  m.executor.stop();
  m.status.stop();
  m.dds.noticeForeign(m.instances);
  m.switches.finishDeactivations();  // an outgoing member whose onDeactivate was still due
  for (auto& in : m.instances) {
    in->end_state = in->state.load();
    if (in->comp)  // the last status and the report count the same foreign samples
      for (PortBase* p : in->comp->ports())
        if (p->direction() == PortDirection::kInput) detail::PortAccess::finalForeign(*static_cast<InputBase*>(p));
  }
  if (m.failure.empty())
    m.barrier.publish(msg::PROCESS_STOPPING, m.executor.epoch(), "");
  else
    m.barrier.publish(msg::PROCESS_FAILED, m.executor.epoch(), m.failure);
  m.status.publish();
  m.shutdownComponents();
  m.status.release();
  m.service.release();
  m.barrier.release();
  m.dds.close(m.instances);
  m.started = false;
}

Runtime::WaitResult Runtime::wait(double timeout_s) {
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    impl_->dds.noticeForeign(impl_->instances);
    impl_->dds.noticeUndeclaredReaders(impl_->instances);
    impl_->dds.noticeIncompatible(impl_->instances, true);
    bool any_finished = false;
    for (const auto& in : impl_->instances) {
      const LifecycleState s = in->state.load();
      if (s == LifecycleState::kError) {
        impl_->wait_reason = rt::who(impl_->ctx, *in) + " is in error: " + in->lastError();
        impl_->failure = impl_->wait_reason;
        return WaitResult::kError;
      }
      if (s == LifecycleState::kFinished && !any_finished) {
        any_finished = true;
        impl_->wait_reason = rt::who(impl_->ctx, *in) + " has finished";
      }
    }
    if (any_finished) return WaitResult::kFinished;
    // In realtime the duration is wall-clock time since the epoch (cycle k of a periodic trigger
    // has time k period): a process whose components only react to data (no periodic trigger, or
    // its data stopped) ends when it is over too, rather than when a cycle stamped after it runs.
    const rt::ProcessContext& ctx = impl_->ctx;
    if (ctx.d.time_mode == TimeMode::kRealtime && ctx.stop_time > 0.0 && ctx.running.load() &&
        rt::monotonicNs() - impl_->executor.epoch() >= static_cast<std::int64_t>(ctx.stop_time * 1e9)) {
      std::ostringstream what;
      what << "the deployment's duration (" << ctx.stop_time << " s of wall-clock time) is over";
      impl_->wait_reason = what.str();
      return WaitResult::kFinished;
    }
    if (const auto peer = impl_->barrier.poll(impl_->wait_reason)) {
      if (*peer != WaitResult::kPeerStopped) impl_->failure = impl_->wait_reason;
      return *peer;
    }
    const double stall = impl_->ctx.opt.stall_timeout >= 0.0
                             ? impl_->ctx.opt.stall_timeout
                             : (impl_->ctx.d.time_mode == TimeMode::kLockstep ? 30.0 : 0.0);
    if (stall > 0.0) {
      const std::uint64_t n = impl_->cyclesRun();
      const auto now = std::chrono::steady_clock::now();
      if (n != impl_->stall_last_activity || impl_->stall_last_activity == 0) {
        impl_->stall_last_activity = n;
        impl_->stall_last_change = now;
      } else if (now - impl_->stall_last_change > std::chrono::duration<double>(stall)) {
        std::string cycles;
        for (const auto& in : impl_->instances)
          cycles += (cycles.empty() ? "" : ", ") + in->spec->name + " " +
                    std::to_string(in->stats.last_cycle.load(std::memory_order_relaxed));
        impl_->wait_reason = "process '" + impl_->ctx.process->name + "' is stalled: no component ran a cycle for " +
                             std::to_string(stall) + " s (last cycles: " + cycles +
                             "); in lockstep a cycle needs every input of its trigger, the plant a command";
        // What no longer matches (a peer or an outsider that left): named, with whom it waits for.
        for (const auto& in : impl_->instances) {
          const std::string u = impl_->dds.unmatched(*in);
          if (!u.empty()) impl_->wait_reason += "; unmatched: " + rt::who(impl_->ctx, *in) + ": " + u;
        }
        impl_->failure = impl_->wait_reason;
        return WaitResult::kError;
      }
    }
    if (timeout_s >= 0.0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s)) {
      impl_->wait_reason = "timeout";
      return WaitResult::kTimeout;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

const std::string& Runtime::waitReason() const { return impl_->wait_reason; }

void Runtime::settle(double quiet_s, double max_s) {
  auto activity = [this] {
    std::uint64_t n = 0;
    for (const auto& in : impl_->instances) {
      n += in->stats.cycles.load(std::memory_order_relaxed);
      if (in->comp)
        for (const PortBase* p : in->comp->ports())
          if (p->direction() == PortDirection::kInput) n += static_cast<const InputBase*>(p)->received();
    }
    return n;
  };
  const auto start = std::chrono::steady_clock::now();
  auto last_change = start;
  std::uint64_t last = activity();
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const auto now = std::chrono::steady_clock::now();
    const std::uint64_t a = activity();
    if (a != last) {
      last = a;
      last_change = now;
    }
    if (now - last_change >= std::chrono::duration<double>(quiet_s)) break;
    if (now - start >= std::chrono::duration<double>(max_s)) return;
  }
  // Best-effort writers return at once; a reliable one waits until its readers have every sample.
  for (const auto& in : impl_->instances)
    for (const auto& w : in->writers) {
      const double left = max_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (left <= 0.0) return;
      w->waitForAcknowledgments(left);
    }
}

namespace {
bool request(rt::InstanceList& instances, const std::string& name, int kind, std::uint64_t at_cycle) {
  Instance* in = instances.find(name);
  if (in == nullptr) return false;
  if (in->group != nullptr) return false;  // a switch-group member: requestSwitch only
  const LifecycleState s = in->state.load();
  if (kind == rt::kActivate && s != LifecycleState::kInactive) return false;
  if (kind == rt::kDeactivate && s != LifecycleState::kActive && s != LifecycleState::kFinished) return false;
  int expected = rt::kNone;
  in->pending_cycle.store(at_cycle, std::memory_order_relaxed);
  return in->pending.compare_exchange_strong(expected, kind, std::memory_order_release);
}
}  // namespace

bool Runtime::requestActivate(const std::string& component, std::uint64_t at_cycle) {
  return request(impl_->instances, component, rt::kActivate, at_cycle);
}

bool Runtime::requestDeactivate(const std::string& component, std::uint64_t at_cycle) {
  return request(impl_->instances, component, rt::kDeactivate, at_cycle);
}

SwitchOutcome Runtime::requestSwitch(const SwitchSpec& spec, std::int64_t arrival_ns) {
  return impl_->switches.request(spec, arrival_ns);
}

LoadOutcome Runtime::loadComponent(const std::string& fragment, const std::string& library, double match_timeout_s) {
  return impl_->loader.load(fragment, library, match_timeout_s);
}

std::vector<SwitchRecord> Runtime::switchLog() const { return impl_->switches.log(); }

std::vector<SwitchGroupReport> Runtime::switchGroups() const { return impl_->switches.report(); }

std::int64_t monotonicNowNs() noexcept { return rt::monotonicNs(); }

LifecycleState Runtime::state(const std::string& component) const {
  const Instance* in = impl_->instances.find(component);
  return in ? in->state.load() : LifecycleState::kUnconfigured;
}

Component* Runtime::find(const std::string& component) const {
  const Instance* in = impl_->instances.find(component);
  return in ? in->comp.get() : nullptr;
}

std::vector<ComponentReport> Runtime::report() const {
  std::vector<ComponentReport> v;
  for (const auto& in : impl_->instances) v.push_back(rt::reportOf(impl_->ctx, *in));
  return v;
}

std::vector<RefusedRequest> Runtime::refusedRequests() const { return impl_->guard.refused(); }

std::uint64_t Runtime::refusedRequestCount() const { return impl_->guard.count(); }

const std::string& Runtime::process() const { return impl_->ctx.process->name; }

int Runtime::domain() const { return impl_->ctx.domain; }

}  // namespace singularis::framework
