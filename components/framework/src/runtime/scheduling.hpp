// Applying a <scheduling> element: to the calling thread (a component's own thread) or to the
// whole process (every thread it has, then memory locking). Off the real-time path: called before
// a thread's first cycle, or by Runtime::start() before any DDS entity exists.
//
// Each function returns "" when everything asked was applied, else one text per refusal, each
// naming what was asked and the errno text the kernel gave ("fifo priority 80: Operation not
// permitted (...)"); the caller prefixes the process or component and decides whether it is an
// error (RuntimeOptions::strict_scheduling) or a warning.
#pragma once

#include "singularis/framework/deployment.hpp"

#include <string>

namespace singularis::framework::rt {

// The calling thread's policy and priority (a priority, or policy="other" written), then its CPU
// affinity (cpus).
std::string applyThreadScheduling(const SchedulingSpec& s);

// Every thread the process has now (listed in /proc/self/task; threads created afterwards inherit
// policy, priority and affinity from the thread that creates them), then, with lock_memory,
// mlockall(MCL_CURRENT | MCL_FUTURE), malloc kept from trimming or mmap'ing, and the heap and the
// calling thread's stack reserves touched once.
std::string applyProcessScheduling(const SchedulingSpec& s);

}  // namespace singularis::framework::rt
