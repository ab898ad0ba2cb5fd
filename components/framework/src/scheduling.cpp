#include "singularis/framework/scheduling.hpp"

#include <alloca.h>
#include <dirent.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

namespace singularis::framework {
namespace {

std::string limitText(int resource, const char* unit, unsigned long long scale) {
  rlimit l{};
  if (getrlimit(resource, &l) != 0) return "?";
  if (l.rlim_cur == RLIM_INFINITY) return "unlimited";
  return std::to_string(static_cast<unsigned long long>(l.rlim_cur) / scale) + unit;
}

std::string onlineCpus() {
  std::ifstream f("/sys/devices/system/cpu/online");
  std::string t;
  std::getline(f, t);
  return t.empty() ? "?" : t;
}

std::string cpuText(const std::vector<int>& cpus) {
  std::string t;
  for (int c : cpus) t += (t.empty() ? "" : " ") + std::to_string(c);
  return t;
}

pid_t threadId() { return static_cast<pid_t>(syscall(SYS_gettid)); }

// Policy and priority of thread `tid` (0: the calling one); errno, or 0.
int setPolicy(pid_t tid, const SchedulingSpec& s) {
  sched_param p{};
  p.sched_priority = s.policy == "other" ? 0 : s.priority;
  const int policy = s.policy == "other" ? SCHED_OTHER : (s.policy == "rr" ? SCHED_RR : SCHED_FIFO);
  return sched_setscheduler(tid, policy, &p) == 0 ? 0 : errno;
}

int setAffinity(pid_t tid, const SchedulingSpec& s) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int cpu : s.cpus)
    if (cpu >= 0 && cpu < CPU_SETSIZE) CPU_SET(cpu, &set);
  return sched_setaffinity(tid, sizeof(set), &set) == 0 ? 0 : errno;
}

bool wantsPolicy(const SchedulingSpec& s) { return s.priority > 0 || (s.policy == "other" && s.policy_given); }

std::string policyProblem(const SchedulingSpec& s, int err) {
  SchedulingSpec asked = s;
  asked.cpus.clear();
  asked.lock_memory = false;
  std::string t = "cannot set " + describeScheduling(asked) + ": " + std::strerror(err);
  if (err == EPERM)
    t += " (needs CAP_SYS_NICE or an rtprio limit of at least " + std::to_string(s.priority) + "; RLIMIT_RTPRIO is " +
         limitText(RLIMIT_RTPRIO, "", 1) + ")";
  return t;
}

std::string affinityProblem(const SchedulingSpec& s, int err) {
  return "cannot set the CPU affinity to cpus " + cpuText(s.cpus) + ": " + std::strerror(err) +
         " (CPUs online here: " + onlineCpus() + ")";
}

std::vector<pid_t> processThreads() {
  std::vector<pid_t> v;
  DIR* d = opendir("/proc/self/task");
  if (d == nullptr) return v;
  while (const dirent* e = readdir(d))
    if (e->d_name[0] != '.') v.push_back(static_cast<pid_t>(std::atoi(e->d_name)));
  closedir(d);
  return v;
}

__attribute__((noinline)) void touchStack(std::size_t bytes) {
  volatile char* p = static_cast<volatile char*>(alloca(bytes));
  const long page = sysconf(_SC_PAGESIZE);
  for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) p[i] = 0;
}

std::string lockMemory(const SchedulingSpec& s) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int err = errno;
    return std::string("cannot lock memory (mlockall): ") + std::strerror(err) +
           " (needs CAP_IPC_LOCK or a memlock limit above the process's size; RLIMIT_MEMLOCK is " +
           limitText(RLIMIT_MEMLOCK, " KiB", 1024) + ")";
  }
  // Freed memory stays in the (locked, faulted) heap; large blocks come from it too.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  if (s.prefault_heap > 0) {
    char* p = static_cast<char*>(std::malloc(s.prefault_heap));
    if (p == nullptr) return "cannot reserve " + std::to_string(s.prefault_heap >> 20) + " MiB of heap: out of memory";
    const long page = sysconf(_SC_PAGESIZE);
    for (std::size_t i = 0; i < s.prefault_heap; i += static_cast<std::size_t>(page)) p[i] = 1;
    std::free(p);
  }
  if (s.prefault_stack > 0) touchStack(s.prefault_stack);
  return {};
}

void append(std::string& to, const std::string& what) {
  if (!what.empty()) to += (to.empty() ? "" : "; ") + what;
}

}  // namespace

std::string applyThreadScheduling(const SchedulingSpec& s) {
  std::string problems;
  if (wantsPolicy(s))
    if (const int err = setPolicy(0, s)) append(problems, policyProblem(s, err));
  if (!s.cpus.empty())
    if (const int err = setAffinity(0, s)) append(problems, affinityProblem(s, err));
  return problems;
}

std::string applyProcessScheduling(const SchedulingSpec& s) {
  // The calling thread first: its refusal is the one to report (another thread's would be the same).
  std::string problems = applyThreadScheduling(s);
  if (problems.empty()) {
    const pid_t self = threadId();
    for (pid_t tid : processThreads()) {
      if (tid == self) continue;
      // ESRCH: the thread ended meanwhile.
      int err = wantsPolicy(s) ? setPolicy(tid, s) : 0;
      if (err == 0 && !s.cpus.empty()) err = setAffinity(tid, s);
      if (err != 0 && err != ESRCH)
        append(problems, "thread " + std::to_string(tid) + ": " + std::strerror(err));
    }
  }
  if (s.lock_memory) append(problems, lockMemory(s));
  return problems;
}

std::string startProcessScheduling(const SchedulingSpec& s, bool* policy_refused) {
  std::string problems;
  if (policy_refused != nullptr) *policy_refused = false;
  if (wantsPolicy(s)) {
    // Tried on this thread, then put back: the refusal is known now, the policy comes later.
    int policy = SCHED_OTHER;
    sched_param before{};
    pthread_getschedparam(pthread_self(), &policy, &before);
    if (const int err = setPolicy(0, s)) {
      append(problems, policyProblem(s, err));
      if (policy_refused != nullptr) *policy_refused = true;
    } else
      pthread_setschedparam(pthread_self(), policy, &before);
  }
  if (!s.cpus.empty()) {
    const pid_t self = threadId();
    if (const int err = setAffinity(0, s)) append(problems, affinityProblem(s, err));
    for (pid_t tid : processThreads()) {
      if (tid == self || !problems.empty()) continue;
      const int err = setAffinity(tid, s);
      if (err != 0 && err != ESRCH) append(problems, "thread " + std::to_string(tid) + ": " + std::strerror(err));
    }
  }
  if (s.lock_memory) append(problems, lockMemory(s));
  return problems;
}

std::string raiseProcessScheduling(const SchedulingSpec& s, const std::vector<long>& except) {
  if (!wantsPolicy(s)) return {};
  std::string problems;
  for (pid_t tid : processThreads()) {
    if (std::find(except.begin(), except.end(), static_cast<long>(tid)) != except.end()) continue;
    const int err = setPolicy(tid, s);
    if (err != 0 && err != ESRCH) append(problems, "thread " + std::to_string(tid) + ": " + policyProblem(s, err));
  }
  return problems;
}

std::optional<SchedulingSpec> observerScheduling(const Deployment& d) {
  std::optional<SchedulingSpec> out;
  for (const ProcessSpec& p : d.processes) {
    if (!p.scheduling || p.scheduling->priority <= 0 || p.scheduling->policy == "other") continue;
    if (!out) {
      out = SchedulingSpec{};
      out->policy = p.scheduling->policy;
      out->priority = p.scheduling->priority;
    }
    out->priority = std::min(out->priority, p.scheduling->priority);
  }
  if (out) out->priority = std::max(1, out->priority - 1);
  return out;
}

}  // namespace singularis::framework
