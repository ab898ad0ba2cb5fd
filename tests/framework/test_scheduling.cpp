// Real-time scheduling as a deployment setting, checked on the kernel's side: a process's
// <scheduling> reaches every thread of the process (the middleware's too: read per thread id from
// /proc/self/task), memory locking shows in VmLck, a component's <scheduling> gives it a thread of
// its own also on the shared executor, and what the machine refuses (a CPU that does not exist, a
// priority or a memory lock without the privilege, made so by the test itself) is an error naming
// the process or component, what was asked and errno's text.
//
// Its own executable: a process's scheduling stays with the test process (each test runs alone).
#include "runtime_test_support.hpp"
#include "test_components.hpp"

#include "singularis/framework/scheduling.hpp"

#include <dirent.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace singularis::framework;

struct ThreadSched {
  pid_t tid = 0;
  std::string name;
  int policy = -1, priority = -1;
  std::vector<int> cpus;
};

std::vector<ThreadSched> processThreads() {
  std::vector<ThreadSched> v;
  DIR* d = opendir("/proc/self/task");
  if (d == nullptr) return v;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    ThreadSched t;
    t.tid = static_cast<pid_t>(std::stoi(e->d_name));
    std::ifstream comm(std::string("/proc/self/task/") + e->d_name + "/comm");
    std::getline(comm, t.name);
    t.policy = sched_getscheduler(t.tid);
    sched_param p{};
    if (sched_getparam(t.tid, &p) == 0) t.priority = p.sched_priority;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(t.tid, sizeof(set), &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) t.cpus.push_back(c);
    if (t.policy >= 0) v.push_back(t);  // (a thread that ended meanwhile)
  }
  closedir(d);
  return v;
}

const ThreadSched* threadNamed(const std::vector<ThreadSched>& v, const std::string& name) {
  for (const ThreadSched& t : v)
    if (t.name == name) return &t;
  return nullptr;
}

long statusKib(const std::string& field) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  return -1;
}

// A realtime source and sink; `process_sched` and `sink_sched` are <scheduling> elements (or "").
std::string deploymentText(const std::string& process_sched, const std::string& sink_sched, int expect = 200) {
  return R"(<?xml version="1.0"?>
<deployment name="scheduling" domain="170" time_mode="realtime">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <process name="main" participant_profile="singularis_participant" executor="shared">
    )" + process_sched + R"(
    <component type="test_source" name="source">
      <trigger period="0.001"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
    <component type="test_sink" name="sink">
      <trigger inputs="in"/>
      )" + sink_sched + R"(
      <param name="expect" value=")" + std::to_string(expect) + R"("/>
      <input port="in" topic="cmd" qos="rt_command"/>
    </component>
    <component type="test_sink" name="sink2">
      <trigger inputs="in"/>
      <param name="expect" value=")" + std::to_string(expect) + R"("/>
      <input port="in" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
)";
}

ValidationResult validatedText(const std::string& text, ComponentRegistry& reg) {
  ValidateOptions o;
  o.plugin_path = {FWTEST_PLUGIN_DIR};
  ValidationResult r = validateDeploymentText(text, std::string(FWTEST_DIR) + "/good/scheduling.xml", reg, o);
  EXPECT_TRUE(r.ok()) << r.diagnostics.format();
  return r;
}

RuntimeOptions strictOn(int domain, std::ostream* log = nullptr) {
  RuntimeOptions o = fwtest::onDomain(domain);
  o.strict_scheduling = true;
  o.log = log;
  return o;
}

TEST(Scheduling, ProcessSchedulingReachesEveryThreadAndLocksMemory) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  const ValidationResult v = validatedText(
      deploymentText(R"(<scheduling policy="rr" priority="7" cpus="0" lock_memory="true" prefault_heap_mib="16"/>)", ""),
      reg);
  const long locked_before = statusKib("VmLck");
  Runtime rt(v.deployment, "main", reg, strictOn(170));
  try {
    rt.start();
  } catch (const RuntimeError& e) {
    // A machine that refuses (no CAP_SYS_NICE, no rtprio or memlock limit): the refusal itself is
    // checked by the tests below.
    GTEST_SKIP() << "this machine refuses the scheduling: " << e.what();
  }
  ASSERT_EQ(rt.wait(20.0), Runtime::WaitResult::kFinished) << formatReport(rt.report());
  const std::vector<ThreadSched> threads = processThreads();
  // The test's main thread, the two component threads, the shared executor's, the status-less
  // runtime's and Fast DDS's own (event, reception, data-sharing, discovery...): many more than 4.
  EXPECT_GT(threads.size(), 6u);
  ASSERT_NE(threadNamed(threads, "source"), nullptr);
  ASSERT_NE(threadNamed(threads, "executor"), nullptr);
  for (const ThreadSched& t : threads) {
    EXPECT_EQ(t.policy, SCHED_RR) << "thread " << t.tid << " (" << t.name << ")";
    EXPECT_EQ(t.priority, 7) << "thread " << t.tid << " (" << t.name << ")";
    EXPECT_EQ(t.cpus, std::vector<int>{0}) << "thread " << t.tid << " (" << t.name << ")";
  }
  const long locked = statusKib("VmLck");
  EXPECT_EQ(locked_before, 0);
  // Everything mapped is locked, the 16 MiB heap reserve included; the heap reserve stays resident.
  EXPECT_GE(locked, 16 * 1024);
  EXPECT_GE(locked, statusKib("VmRSS") * 9 / 10);
  rt.stop();
}

// The two steps of Runtime::start(): the start's work runs under the normal scheduler (the
// policy only tried, and put back: a realtime start cannot starve the loops of other processes),
// the affinity and the memory lock already hold; the raise reaches every thread the process has
// then (those created in between too), except the ones that set their own.
TEST(Scheduling, TheStartRunsUnderTheNormalSchedulerAndTheRaiseReachesEveryThread) {
  SchedulingSpec s;
  s.policy = "rr";
  s.priority = 7;
  s.cpus = {0};
  bool refused = true;
  const std::string problems = startProcessScheduling(s, &refused);
  // The suite runs as root (tools/test.sh installs with apt-get; cli.output_files needs mknod), so
  // a refusal here is a failure naming the privilege, not a skip counted as a pass.
  ASSERT_TRUE(problems.empty()) << "SCHED_RR 7 on CPU 0 refused (run the suite as root or with CAP_SYS_NICE): "
                                << problems;
  EXPECT_FALSE(refused);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER) << "the start runs at the real-time policy";
  std::atomic<bool> quit{false};
  std::atomic<pid_t> ids[2] = {0, 0};
  std::vector<std::thread> started;  // one created during the start, one that keeps its own policy
  for (int i = 0; i < 2; ++i)
    started.emplace_back([&, i] {
      ids[i] = static_cast<pid_t>(syscall(SYS_gettid));
      while (!quit) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
  while (ids[0] == 0 || ids[1] == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  for (const ThreadSched& t : processThreads()) {
    EXPECT_EQ(t.policy, SCHED_OTHER) << "thread " << t.tid << " (" << t.name << ") before the raise";
    EXPECT_EQ(t.cpus, std::vector<int>{0}) << "thread " << t.tid << " (" << t.name << ")";
  }
  EXPECT_EQ(raiseProcessScheduling(s, {static_cast<long>(ids[1].load())}), "");
  for (const ThreadSched& t : processThreads()) {
    const bool own = t.tid == ids[1];
    EXPECT_EQ(t.policy, own ? SCHED_OTHER : SCHED_RR) << "thread " << t.tid << " (" << t.name << ") after the raise";
    EXPECT_EQ(t.priority, own ? 0 : 7) << "thread " << t.tid << " (" << t.name << ")";
  }
  quit = true;
  for (std::thread& t : started) t.join();
}

// A component with a <scheduling> leaves the shared executor for a thread of its own with that
// scheduling; the others stay on the executor with the process's.
TEST(Scheduling, ComponentSchedulingGetsAThreadOfItsOwnOnTheSharedExecutor) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  const ValidationResult v = validatedText(deploymentText("", R"(<scheduling policy="fifo" priority="5" cpus="0"/>)"), reg);
  Runtime rt(v.deployment, "main", reg, strictOn(171));
  try {
    rt.start();
  } catch (const RuntimeError& e) {
    GTEST_SKIP() << "this machine refuses the scheduling: " << e.what();
  }
  ASSERT_TRUE(fwtest::waitFor(
      [&] { return rt.state("sink") == LifecycleState::kFinished && rt.state("sink2") == LifecycleState::kFinished; },
      20.0))
      << formatReport(rt.report());
  const std::vector<ThreadSched> threads = processThreads();
  const ThreadSched* sink = threadNamed(threads, "sink");
  const ThreadSched* executor = threadNamed(threads, "executor");
  ASSERT_NE(sink, nullptr) << "the scheduled component has no thread of its own";
  ASSERT_NE(executor, nullptr);
  EXPECT_EQ(threadNamed(threads, "sink2"), nullptr) << "sink2 has no scheduling: it runs on the executor";
  EXPECT_EQ(sink->policy, SCHED_FIFO);
  EXPECT_EQ(sink->priority, 5);
  EXPECT_EQ(sink->cpus, std::vector<int>{0});
  EXPECT_EQ(executor->policy, SCHED_OTHER);
  rt.stop();
  // Both received the same commands, each on its thread.
  for (const char* name : {"sink", "sink2"}) {
    auto* s = dynamic_cast<fwtest::Sink*>(rt.find(name));
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->cycles.size(), 200u) << name;
    EXPECT_TRUE(s->stamp_matches) << name;
  }
}

// CPU 1023 exists on no machine this runs on: the kernel refuses the affinity with EINVAL.
TEST(Scheduling, ACpuThatDoesNotExistIsAnErrorNamingTheProcess) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ASSERT_LT(sysconf(_SC_NPROCESSORS_CONF), 1024);
  const ValidationResult v = validatedText(deploymentText(R"(<scheduling cpus="1023"/>)", ""), reg);
  Runtime rt(v.deployment, "main", reg, strictOn(172));
  try {
    rt.start();
    FAIL() << "start() accepted an affinity to CPU 1023";
  } catch (const RuntimeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("good/scheduling.xml:6:5"), std::string::npos) << m;
    EXPECT_NE(m.find("process 'main'"), std::string::npos) << m;
    EXPECT_NE(m.find("cpus 1023"), std::string::npos) << m;
    EXPECT_NE(m.find("Invalid argument"), std::string::npos) << m;
    EXPECT_NE(m.find("CPUs online here: "), std::string::npos) << m;
  }
}

TEST(Scheduling, ACpuThatDoesNotExistForAComponentIsAWarningByDefault) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  const ValidationResult v = validatedText(deploymentText("", R"(<scheduling cpus="1023"/>)", 50), reg);
  std::ostringstream log;
  RuntimeOptions o = fwtest::onDomain(173);
  o.log = &log;
  Runtime rt(v.deployment, "main", reg, o);
  rt.start();  // not strict: the run goes on without it
  EXPECT_EQ(rt.wait(20.0), Runtime::WaitResult::kFinished) << formatReport(rt.report());
  rt.stop();
  const std::string m = log.str();
  EXPECT_NE(m.find("warning: process 'main': the machine refused the scheduling"), std::string::npos) << m;
  EXPECT_NE(m.find("component 'sink'"), std::string::npos) << m;
  EXPECT_NE(m.find("cpus 1023: Invalid argument"), std::string::npos) << m;
}

// In a child process without the privilege (root drops to nobody; everyone's limits lowered to 0),
// start() fails; returns "refused: " and the message, or why the child could not get there.
std::string refusedInChild(const ValidationResult& v, ComponentRegistry& reg, int domain) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::string out;
    const rlimit zero{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &zero) != 0 || setrlimit(RLIMIT_MEMLOCK, &zero) != 0) out = "setrlimit failed";
    if (out.empty() && geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) out = "cannot drop root";
    if (out.empty()) {
      try {
        Runtime rt(v.deployment, "main", reg, strictOn(domain));
        rt.start();
        out = "start() succeeded";
      } catch (const RuntimeError& e) {
        out = std::string("refused: ") + e.what();
      }
    }
    if (write(fds[1], out.data(), out.size()) < 0) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  std::string got;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) got.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return got;
}

TEST(Scheduling, APriorityWithoutThePrivilegeIsAnErrorWithErrnoText) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  const ValidationResult v = validatedText(deploymentText(R"(<scheduling policy="fifo" priority="10"/>)", ""), reg);
  const std::string m = refusedInChild(v, reg, 174);
  if (m == "cannot drop root") GTEST_SKIP() << "root cannot become nobody here (a container without setuid)";
  ASSERT_EQ(m.rfind("refused: ", 0), 0u) << m;
  EXPECT_NE(m.find("process 'main'"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot set fifo priority 10: Operation not permitted"), std::string::npos) << m;
  EXPECT_NE(m.find("RLIMIT_RTPRIO is 0"), std::string::npos) << m;
}

TEST(Scheduling, MemoryLockingWithoutThePrivilegeIsAnErrorWithErrnoText) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  const ValidationResult v = validatedText(deploymentText(R"(<scheduling lock_memory="true"/>)", ""), reg);
  const std::string m = refusedInChild(v, reg, 175);
  if (m == "cannot drop root") GTEST_SKIP() << "root cannot become nobody here (a container without setuid)";
  ASSERT_EQ(m.rfind("refused: ", 0), 0u) << m;
  EXPECT_NE(m.find("process 'main'"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot lock memory (mlockall): "), std::string::npos) << m;
  EXPECT_NE(m.find("RLIMIT_MEMLOCK is 0 KiB"), std::string::npos) << m;
}

}  // namespace
