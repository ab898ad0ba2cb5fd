#include "switch_groups.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace singularis::framework::rt {

void SwitchCoordinator::build() {
  for (auto& in : instances_) {
    if (in->spec->group.empty()) continue;
    SwitchGroup* g = group(in->spec->group);
    if (g == nullptr) {
      groups_.push_back(std::make_unique<SwitchGroup>());
      g = groups_.back().get();
      g->name = in->spec->group;
    }
    if (g->members.size() >= static_cast<std::size_t>(SwitchGroup::kNone))
      throw RuntimeError(in->spec->where.str() + ": " + who(ctx_, *in) + ": switch group '" + g->name +
                         "' has more than " + std::to_string(SwitchGroup::kNone) + " members");
    in->group = g;
    in->group_index = static_cast<int>(g->members.size());
    g->members.push_back(in.get());
  }
  for (auto& g : groups_) {
    int active = SwitchGroup::kNone;
    for (Instance* m : g->members)
      if (m->spec->start_active && active == SwitchGroup::kNone) active = m->group_index;
    g->word.store(SwitchGroup::pack(0, active, active, 0, false));
    for (Instance* m : g->members) m->group_should = m->group_index == active;
  }
}

void SwitchCoordinator::decide(Instance& in, std::uint64_t c) noexcept {
  SwitchGroup& g = *in.group;
  in.started.store(c + 1, std::memory_order_seq_cst);
  std::uint64_t w = g.word.load(std::memory_order_seq_cst);
  while (SwitchGroup::pending(w)) {
    std::uint64_t since = c;
    for (const Instance* m : g.members)
      if (m != &in) since = std::max(since, m->started.load(std::memory_order_seq_cst));
    const std::uint64_t fixed = SwitchGroup::pack(since, SwitchGroup::now(w), SwitchGroup::target(w), 0, false);
    if (g.word.compare_exchange_weak(w, fixed, std::memory_order_seq_cst)) w = fixed;
  }
  const bool should = SwitchGroup::activeAt(w, c) == in.group_index;
  if (should == in.group_should) return;
  in.group_should = should;
  const LifecycleState s = in.state.load();
  if (should && s == LifecycleState::kInactive) {
    in.took_over_ns.store(monotonicNs(), std::memory_order_relaxed);
    ComponentStats::bump(in.stats.activations);
    in.stats.state_since_cycle.store(c, std::memory_order_relaxed);
    in.stats.active_since_cycle.store(c, std::memory_order_relaxed);
    in.take_over = true;
    in.state.store(LifecycleState::kActive);
  } else if (!should && (s == LifecycleState::kActive || s == LifecycleState::kFinished)) {
    in.stats.state_since_cycle.store(c, std::memory_order_relaxed);
    in.state.store(LifecycleState::kInactive);
  }
}

bool SwitchCoordinator::settled(const SwitchGroup& g, std::uint64_t w) {
  if (SwitchGroup::pending(w)) return false;
  for (const Instance* m : g.members)
    if (m->started.load(std::memory_order_seq_cst) < SwitchGroup::since(w) + 1) return false;
  return true;
}

int SwitchCoordinator::actualActive(const SwitchGroup& g) {
  for (const Instance* m : g.members) {
    const LifecycleState s = m->state.load();
    if (s == LifecycleState::kActive || s == LifecycleState::kFinished) return m->group_index;
  }
  return SwitchGroup::kNone;
}

std::uint64_t SwitchCoordinator::lastStarted(const SwitchGroup& g) {
  std::uint64_t last = 0;
  for (const Instance* m : g.members) last = std::max(last, m->started.load(std::memory_order_seq_cst));
  return last == 0 ? 0 : last - 1;
}

void SwitchCoordinator::finishDeactivation(SwitchGroup& g, std::string* problem) {
  Instance* out = g.deactivate_later;
  if (out == nullptr || !settled(g, g.word.load())) return;
  g.deactivate_later = nullptr;
  if (out->state.load() != LifecycleState::kInactive) return;
  if (!hook(*out, "onDeactivate", [&] { out->comp->onDeactivate(); }) && problem != nullptr)
    *problem = who(ctx_, *out) + ": " + out->lastError();
}

SwitchOutcome SwitchCoordinator::request(const SwitchSpec& spec, std::int64_t arrival_ns) {
  if (arrival_ns == 0) arrival_ns = monotonicNs();
  std::lock_guard<std::mutex> lock(mutex_);
  SwitchOutcome out;
  std::vector<std::string> problems;
  struct Part {
    SwitchGroup* group = nullptr;
    Instance* in = nullptr;   // incoming member
    Instance* out = nullptr;  // outgoing member (nullptr: none is active)
    bool named_out = false;
    bool ok = true;
    std::uint64_t word = 0, since = 0, requested = 0;
  };
  std::vector<Part> parts;
  auto refuse = [&](Part* part, const std::string& why) {
    problems.push_back(why);
    if (part != nullptr) part->ok = false;
  };
  if (!ctx_.running.load()) {
    out.reason = "process '" + ctx_.process->name + "' is not running";
    return out;
  }
  if (spec.activate.empty() && spec.deactivate.empty()) {
    out.reason = "nothing to switch: name a component to activate";
    return out;
  }
  // Off the real-time threads: check every name and find each group's part.
  auto resolve = [&](const std::string& name, const char* what) -> Instance* {
    const ProcessSpec* where = nullptr;
    const ComponentSpec* c = ctx_.d.findComponent(name, &where);
    Instance* loaded = c == nullptr ? instances_.find(name) : nullptr;  // loaded into this process
    const auto elsewhere = loaded_elsewhere_.find(name);
    if (c == nullptr && loaded == nullptr && elsewhere != loaded_elsewhere_.end()) {
      refuse(nullptr, "component '" + name + "' was loaded into process '" + elsewhere->second + "', not into '" +
                          ctx_.process->name + "': name components of one process in a request");
      return nullptr;
    }
    if (c == nullptr && loaded == nullptr) {
      refuse(nullptr, "no component '" + name + "' in deployment '" + ctx_.d.name + "'");
      return nullptr;
    }
    if (c != nullptr && where != ctx_.process) {
      refuse(nullptr, "component '" + name + "' runs in process '" + where->name + "', not in '" + ctx_.process->name +
                          "': a switch is made by the process that hosts the switch group (name components of one "
                          "process in a request)");
      return nullptr;
    }
    Instance* in = instances_.find(name);
    if (in == nullptr || in->group == nullptr) {
      refuse(nullptr, std::string("component '") + name + "' is in no switch group (declare group=\"...\" to " +
                          what + " it at run time)");
      return nullptr;
    }
    return in;
  };
  for (const std::string& name : spec.activate) {
    Instance* in = resolve(name, "activate");
    if (in == nullptr) continue;
    Part* same = nullptr;
    for (Part& p : parts)
      if (p.group == in->group) same = &p;
    if (same != nullptr) {
      refuse(same, "components '" + same->in->spec->name + "' and '" + name + "' of switch group '" +
                       in->group->name + "' cannot both be activated");
      continue;
    }
    Part p;
    p.group = in->group;
    p.in = in;
    const LifecycleState st = in->state.load();
    if (st == LifecycleState::kActive || st == LifecycleState::kFinished)
      refuse(&p, "component '" + name + "' is already active");
    else if (st == LifecycleState::kError)
      refuse(&p, "component '" + name + "' is in error: " + in->lastError());
    else if (st != LifecycleState::kInactive)
      refuse(&p, "component '" + name + "' is " + toString(st) + ", not inactive");
    const int active = actualActive(*in->group);
    if (active != SwitchGroup::kNone && active != in->group_index) p.out = in->group->members[active];
    parts.push_back(p);
  }
  for (const std::string& name : spec.deactivate) {
    Instance* in = resolve(name, "deactivate");
    if (in == nullptr) continue;
    Part* part = nullptr;
    for (Part& p : parts)
      if (p.group == in->group) part = &p;
    if (part == nullptr) {
      refuse(nullptr, "deactivating '" + name + "' without activating another member of switch group '" +
                          in->group->name + "' would leave its command topic without a writer");
      continue;
    }
    if (part->out != in) {
      refuse(part, "component '" + name + "' is not active" +
                       (part->out ? " (the active member of switch group '" + in->group->name + "' is '" +
                                        part->out->spec->name + "')"
                                  : std::string()));
      continue;
    }
    part->named_out = true;
  }
  for (Part& p : parts) {
    SwitchGroup& g = *p.group;
    finishDeactivation(g, nullptr);
    const std::uint64_t w = g.word.load();
    if (p.ok && !settled(g, w) && !(SwitchGroup::since(w) == 0 && !SwitchGroup::pending(w)))
      refuse(&p, "the previous switch of group '" + g.name + "' (at cycle " + std::to_string(SwitchGroup::since(w)) +
                     ") has not been reached by all of its members yet");
  }
  if (spec.strict && !problems.empty()) {
    out.reason = joinReasons(problems);
    return out;
  }
  // Prepare the incoming members (onActivate, off the real-time threads).
  for (Part& p : parts) {
    if (!p.ok) continue;
    try {
      p.in->comp->onActivate();
    } catch (const std::exception& e) {
      refuse(&p, "component '" + p.in->spec->name + "': onActivate failed: " + e.what());
    } catch (...) {
      refuse(&p, "component '" + p.in->spec->name + "': onActivate failed with an unknown exception");
    }
  }
  auto undoPrepared = [&] {
    for (Part& p : parts)
      if (p.ok) {
        try {
          p.in->comp->onDeactivate();
        } catch (...) {
        }
        p.ok = false;
      }
  };
  if (spec.strict && !problems.empty()) {
    undoPrepared();
    out.reason = joinReasons(problems);
    return out;
  }
  // Post: from here on the member threads decide the cycle.
  for (Part& p : parts) {
    if (!p.ok) continue;
    SwitchGroup& g = *p.group;
    std::uint64_t w = g.word.load();
    const int active = p.out ? p.out->group_index : SwitchGroup::kNone;
    // The word follows the states (a member that finished or failed may have changed them).
    if (SwitchGroup::now(w) != active || SwitchGroup::before(w) != active)
      w = SwitchGroup::pack(lastStarted(g) + 1, active, active, 0, false);
    p.requested = lastStarted(g);
    g.word.store(SwitchGroup::pack(SwitchGroup::since(w), SwitchGroup::before(w), SwitchGroup::now(w),
                                   p.in->group_index, true),
                 std::memory_order_seq_cst);
  }
  // Wait until every posted switch is fixed and reached by every member of its group.
  const double timeout = spec.timeout > 0.0 ? spec.timeout : 2.0;
  const std::int64_t deadline = monotonicNs() + static_cast<std::int64_t>(timeout * 1e9);
  for (Part& p : parts) {
    if (!p.ok) continue;
    SwitchGroup& g = *p.group;
    while (true) {
      const std::uint64_t w = g.word.load();
      if (settled(g, w)) break;
      if (ctx_.stopping.load() || monotonicNs() > deadline) {
        if (SwitchGroup::pending(w)) {
          std::uint64_t expected = w;
          const std::uint64_t revoked =
              SwitchGroup::pack(SwitchGroup::since(w), SwitchGroup::before(w), SwitchGroup::now(w), 0, false);
          if (g.word.compare_exchange_strong(expected, revoked)) {
            try {
              p.in->comp->onDeactivate();
            } catch (...) {
            }
            refuse(&p, "switch group '" + g.name + "' ran no cycle within " + std::to_string(timeout) +
                           " s (last started cycle " + std::to_string(lastStarted(g)) +
                           "): not switched (is the deployment stalled or finished?)");
            break;
          }
          continue;  // fixed meanwhile
        }
        // Fixed but not yet reached by every member: it will happen; onDeactivate comes later.
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    if (!p.ok) continue;
    const std::uint64_t w = g.word.load();
    p.since = SwitchGroup::since(w);
    p.word = w;
    g.deactivate_later = p.out;
    std::string problem;
    finishDeactivation(g, &problem);
    if (!problem.empty()) problems.push_back("after the switch: " + problem);
    ++g.switches;
    SwitchRecord r;
    r.group = g.name;
    r.from = p.out ? p.out->spec->name : "";
    r.to = p.in->spec->name;
    r.requested_cycle = p.requested;
    r.effective_cycle = p.since;
    const std::int64_t took = p.in->took_over_ns.load(std::memory_order_relaxed);
    r.latency = settled(g, w) && took > 0 ? static_cast<double>(took - arrival_ns) * 1e-9 : 0.0;
    log_.push_back(r);
    if (out.activated.empty()) {
      out.requested_cycle = r.requested_cycle;
      out.effective_cycle = r.effective_cycle;
      out.latency = r.latency;
    }
    out.activated.push_back(r.to);
    if (p.out) out.deactivated.push_back(r.from);
  }
  out.done = problems.empty();
  out.reason = joinReasons(problems);
  return out;
}

std::string SwitchCoordinator::joinReasons(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : "; ") + x;
  return s;
}

void SwitchCoordinator::finishDeactivations() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& g : groups_) {
    Instance* out = g->deactivate_later;
    g->deactivate_later = nullptr;
    if (out != nullptr && out->state.load() == LifecycleState::kInactive)
      hook(*out, "onDeactivate", [&] { out->comp->onDeactivate(); });
  }
}

std::vector<SwitchRecord> SwitchCoordinator::log() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return log_;
}

std::vector<SwitchGroupReport> SwitchCoordinator::report() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<SwitchGroupReport> v;
  for (const auto& g : groups_) {
    SwitchGroupReport r;
    r.name = g->name;
    const int a = actualActive(*g);
    if (a != SwitchGroup::kNone) {
      r.active = g->members[static_cast<std::size_t>(a)]->spec->name;
      r.active_since_cycle = g->members[static_cast<std::size_t>(a)]->stats.active_since_cycle.load();
    }
    r.switches = g->switches;
    v.push_back(r);
  }
  return v;
}

const ProcessSpec* SwitchCoordinator::ownerOf(const std::vector<std::string>& names) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string& n : names) {
    const ProcessSpec* p = nullptr;
    if (ctx_.d.findComponent(n, &p) != nullptr) return p;
    if (instances_.find(n) != nullptr) return ctx_.process;  // loaded here
    const auto it = loaded_elsewhere_.find(n);
    if (it != loaded_elsewhere_.end() && ctx_.d.findProcess(it->second) != nullptr)
      return ctx_.d.findProcess(it->second);
  }
  return ctx_.d.processes.empty() ? nullptr : &ctx_.d.processes.front();
}

void SwitchCoordinator::learnLoad(const std::string& component, const std::string& process) {
  std::lock_guard<std::mutex> lock(mutex_);
  loaded_elsewhere_[component] = process;
}

bool SwitchCoordinator::nameTaken(const std::string& name) const {
  return instances_.find(name) != nullptr || loaded_elsewhere_.count(name) != 0 ||
         ctx_.d.findComponent(name) != nullptr;
}

SwitchGroup* SwitchCoordinator::group(const std::string& name) const {
  for (const auto& g : groups_)
    if (g->name == name) return g.get();
  return nullptr;
}

void SwitchCoordinator::join(Instance& in, const std::string& name) {
  SwitchGroup* g = group(name);
  if (g == nullptr) {
    groups_.push_back(std::make_unique<SwitchGroup>());
    g = groups_.back().get();
    g->name = name;
    g->word.store(SwitchGroup::pack(0, SwitchGroup::kNone, SwitchGroup::kNone, 0, false));
  }
  in.group = g;
  in.group_index = static_cast<int>(g->members.size());
  in.group_should = false;
  g->members.push_back(&in);
}

}  // namespace singularis::framework::rt
