// Applying a <scheduling> element (deployment.hpp, SchedulingSpec): to the calling thread (a
// component's own thread) or to the whole process (every thread it has, then memory locking).
// Runtime::start() applies the process's before any DDS entity exists; a program that must keep
// pace with a deployment (its recorder) can apply one to itself. Never on a real-time path.
//
// Each function returns "" when everything asked was applied, else one text per refusal, each
// naming what was asked and the errno text the kernel gave ("cannot set fifo priority 80:
// Operation not permitted (...)"); the caller names the process or component and decides whether
// it is an error (RuntimeOptions::strict_scheduling) or a warning.
#pragma once

#include "singularis/framework/deployment.hpp"

#include <optional>
#include <string>
#include <vector>

namespace singularis::framework {

// The calling thread's policy and priority (a priority, or policy="other" written), then its CPU
// affinity (cpus).
std::string applyThreadScheduling(const SchedulingSpec& s);

// Every thread the process has now (listed in /proc/self/task; threads created afterwards inherit
// policy, priority and affinity from the thread that creates them), then, with lock_memory,
// mlockall(MCL_CURRENT | MCL_FUTURE), malloc kept from trimming or mmap'ing, and the heap and the
// calling thread's stack reserves touched once.
std::string applyProcessScheduling(const SchedulingSpec& s);

// The same in two steps, as Runtime::start() applies a deployment's process scheduling, so that
// the start's CPU-bound work (configuring, creating and matching DDS entities, populating locked
// memory) runs under the normal scheduler and cannot starve the real-time threads of other
// processes of the host (docs/realtime.md, "Starts"):
//  * startProcessScheduling: the CPU affinity of every thread; the policy tried on the calling
//    thread and put back (the refusal is reported here, before anything starts); memory locked
//    and the reserves touched, under the normal scheduler;
//  * raiseProcessScheduling: the policy and priority of every thread the process has then (the
//    calling one too), except those listed (threads that set their own: the supervision thread);
//    threads created afterwards inherit it from their creator.
// (`policy_refused`: set when the policy itself was refused: raiseProcessScheduling is pointless then.)
std::string startProcessScheduling(const SchedulingSpec& s, bool* policy_refused = nullptr);
std::string raiseProcessScheduling(const SchedulingSpec& s, const std::vector<long>& except = {});

// For a program that reads a deployment's topics and must keep its pace without taking it from
// the deployment (a recorder of a realtime run): the real-time policy of the deployment's
// processes at one priority below the lowest of them (no affinity, no memory locking); nothing
// when no process asks for a real-time priority.
std::optional<SchedulingSpec> observerScheduling(const Deployment& d);

}  // namespace singularis::framework
