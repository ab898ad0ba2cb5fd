// The switch coordinator: the process's switch groups (components with group="..." in one
// process, normally the controllers writing one command topic, exactly one of them active), the
// word each group's members decide from, switch requests, the switch log, and which components
// other processes of the deployment have loaded (so that a request naming one is theirs).
//
// Threads: decide() runs on each member's thread at the start of every cycle (real-time: atomics
// only). Everything else runs off the real-time threads under one mutex, the coordinator's: a
// switch request (a caller of Runtime::requestSwitch or the switch service's thread) holds it
// until its switch is fixed; the loader holds it (lock()) for a whole load, since a load adds a
// member to a group; the reports and the service's routing take it briefly. build() runs before
// any thread starts.
#pragma once

#include "instance.hpp"

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace singularis::framework::rt {

// The members of one switch group in this process and the word they decide from. The word packs
// (least significant first) `since` (40 bits: the switch cycle), `before` and `now` (6 bits each:
// the member active before `since` and from `since` on) and, while a switch is posted but no cycle
// has fixed its `since` yet, `target` (6 bits) and a pending bit. A member thread at the start of
// cycle c stores started = c + 1, then reads the word; a pending switch is fixed by the first
// thread to see it with since = max(c, started of every other member) (every cycle a member
// may have decided from the old word is below it) by one compare-exchange. Sequentially
// consistent atomics make that argument hold (a store, then a load, on each side).
struct SwitchGroup {
  static constexpr std::uint64_t kSinceMask = (std::uint64_t{1} << 40) - 1;
  static constexpr int kNone = 63;
  static std::uint64_t pack(std::uint64_t since, int before, int now, int target, bool pending) {
    return (since & kSinceMask) | (static_cast<std::uint64_t>(before) << 40) |
           (static_cast<std::uint64_t>(now) << 46) | (static_cast<std::uint64_t>(target) << 52) |
           (static_cast<std::uint64_t>(pending) << 58);
  }
  static std::uint64_t since(std::uint64_t w) { return w & kSinceMask; }
  static int before(std::uint64_t w) { return static_cast<int>((w >> 40) & 63); }
  static int now(std::uint64_t w) { return static_cast<int>((w >> 46) & 63); }
  static int target(std::uint64_t w) { return static_cast<int>((w >> 52) & 63); }
  static bool pending(std::uint64_t w) { return ((w >> 58) & 1) != 0; }
  static int activeAt(std::uint64_t w, std::uint64_t cycle) { return cycle >= since(w) ? now(w) : before(w); }

  std::string name;
  FixedList<Instance*, kNone> members;  // a loaded component is appended while the members run
  std::atomic<std::uint64_t> word{0};
  // Service side (under the coordinator's mutex).
  std::uint64_t switches = 0;
  Instance* deactivate_later = nullptr;  // outgoing member whose onDeactivate is still due
};

class SwitchCoordinator {
 public:
  SwitchCoordinator(const ProcessContext& ctx, InstanceList& instances) : ctx_(ctx), instances_(instances) {}

  // The groups of the declared components, each with its member declared active. Throws
  // RuntimeError for a group of too many members.
  void build();

  // The member's thread, at the start of cycle c (before anything else of the cycle): who is
  // active at c, and the lifecycle transition if that changed. Real-time: no allocation, no lock.
  static void decide(Instance& in, std::uint64_t c) noexcept;

  // Runtime::requestSwitch (see runtime.hpp).
  SwitchOutcome request(const SwitchSpec& spec, std::int64_t arrival_ns);

  // At stop, the threads joined: the onDeactivate of every outgoing member still due.
  void finishDeactivations();

  std::vector<SwitchRecord> log() const;
  std::vector<SwitchGroupReport> report() const;

  // The process that answers a switch request naming `names` (activations first): the one hosting
  // the first component the deployment knows (declared, loaded here or loaded elsewhere); the
  // first process when it names none, so that exactly one process replies.
  const ProcessSpec* ownerOf(const std::vector<std::string>& names) const;
  // Another process of the deployment has loaded `component` (from its load reply).
  void learnLoad(const std::string& component, const std::string& process);

  // ---- for the loader, which holds lock() for the whole load ----
  std::unique_lock<std::mutex> lock() const { return std::unique_lock<std::mutex>(mutex_); }
  // Whether a component of that name is declared, loaded here or loaded elsewhere.
  bool nameTaken(const std::string& name) const;
  // The group of that name (nullptr: none yet).
  SwitchGroup* group(const std::string& name) const;
  // Makes `in` an inactive member of group `name` (created if new). No switch is pending: a
  // switch holds the lock until its own is fixed.
  void join(Instance& in, const std::string& name);

  static std::string joinReasons(const std::vector<std::string>& v);

 private:
  // Every member has started a cycle >= `since`: the word's switch is behind all of them.
  static bool settled(const SwitchGroup& g, std::uint64_t w);
  static int actualActive(const SwitchGroup& g);
  static std::uint64_t lastStarted(const SwitchGroup& g);
  // Calls the outgoing member's onDeactivate once its thread has left it.
  void finishDeactivation(SwitchGroup& g, std::string* problem);

  const ProcessContext& ctx_;
  InstanceList& instances_;
  mutable std::mutex mutex_;  // one switch or load at a time; the groups' service-side fields, the log, loaded_elsewhere_
  std::vector<std::unique_ptr<SwitchGroup>> groups_;
  std::vector<SwitchRecord> log_;
  std::map<std::string, std::string> loaded_elsewhere_;  // loaded by another process: name -> process
};

}  // namespace singularis::framework::rt
