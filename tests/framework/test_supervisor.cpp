// The process supervisor (supervisor.hpp) over real child processes: the built `singularis`
// program running each process of tests/framework/supervised/three_processes.xml (toy components
// from the test plugin), and shell children for the cases no deployment makes on purpose. Every
// test has its own DDS domain (150..154, 160..161). Also the parameter roles and overrides the CLI's
// --metrics and --set are built on (parameter_override.hpp).
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/parameter_override.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/shm_cleanup.hpp"
#include "singularis/framework/supervisor.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <utime.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

namespace {
using namespace singularis::framework;
using Clock = std::chrono::steady_clock;

const std::string kFile = std::string(FWTEST_DIR) + "/supervised/three_processes.xml";
const std::string kSingularis = FWTEST_SINGULARIS;

bool exitedWith(int st, int code) { return WIFEXITED(st) && WEXITSTATUS(st) == code; }
bool killedBy(int st, int sig) { return WIFSIGNALED(st) && WTERMSIG(st) == sig; }

// The deployment's process names, as the CLI reads them: from the validated file.
std::vector<std::string> processNames() {
  ComponentRegistry reg;
  ValidateOptions o;
  o.plugin_path = {FWTEST_PLUGIN_DIR};
  const ValidationResult v = validateDeployment(kFile, reg, o);
  EXPECT_TRUE(v.ok()) << v.diagnostics.format();
  std::vector<std::string> names;
  for (const ProcessSpec& p : v.deployment.processes) names.push_back(p.name);
  return names;
}

// Each process as `singularis deploy FILE --process NAME --report-out ...`, what the CLI's
// supervisor runs; the children find the toy plugin through SINGULARIS_PLUGIN_PATH.
void startDeployment(Supervisor& s, int domain, const std::vector<std::string>& sets) {
  setenv("SINGULARIS_PLUGIN_PATH", FWTEST_PLUGIN_DIR, 1);
  for (const std::string& name : processNames()) {
    std::vector<std::string> args = {"singularis", "deploy", kFile, "--process", name, "--domain",
                                     std::to_string(domain), "--report-out", s.reportFile(name)};
    for (const std::string& set : sets) args.insert(args.end(), {"--set", set});
    s.start(name, kSingularis, args);
  }
}

// Ended on the supervisor's SIGTERM, or first on hearing over DDS that another process had
// stopped on it: exit status 0 either way.
::testing::AssertionResult stoppedCleanly(const ProcessOutcome& p) {
  if (!exitedWith(p.wait_status, 0)) return ::testing::AssertionFailure() << p.name << ": " << describeExit(p.wait_status);
  const bool peer = p.reason.rfind("process '", 0) == 0 && p.reason.size() > 9 &&
                    p.reason.compare(p.reason.size() - 9, 9, "' stopped") == 0;
  if (p.reason != "stopped by SIGTERM" && !peer) return ::testing::AssertionFailure() << p.name << ": " << p.reason;
  return ::testing::AssertionSuccess();
}

const ComponentReport* component(const SupervisorResult& r, const std::string& name) {
  for (const ComponentReport& c : r.components)
    if (c.name == name) return &c;
  return nullptr;
}

std::string failures(const SupervisorResult& r) {
  std::string s;
  for (const std::string& f : r.failures) s += f + "\n";
  return s;
}

// Lets the processes run (past their start barrier) for `seconds`; none may end meanwhile.
void letItRun(Supervisor& s, double seconds) { ASSERT_EQ(s.wait(seconds), Supervisor::WaitResult::kTimeout); }

TEST(Supervisor, CleanRunEndsEveryProcessAndMergesTheirReports) {
  std::string dir;
  {
    Supervisor s;
    dir = s.directory();
    ASSERT_TRUE(std::filesystem::is_directory(dir));
    // 150 instead of the file's 200: the override reaches the child that hosts the counter.
    startDeployment(s, 150, {"counter.stop_after=150"});
    ASSERT_EQ(s.wait(60.0), Supervisor::WaitResult::kEnded);
    const SupervisorResult r = s.result();
    EXPECT_TRUE(r.ok()) << failures(r);
    EXPECT_FALSE(r.stop_requested);
    ASSERT_EQ(r.processes.size(), 3u);
    for (const ProcessOutcome& p : r.processes) {
      EXPECT_TRUE(exitedWith(p.wait_status, 0)) << p.name << ": " << describeExit(p.wait_status);
      EXPECT_TRUE(p.has_report) << p.name << ": " << p.reason;
    }
    EXPECT_EQ(r.find("source")->reason, "process 'source' component 'counter' has finished");
    // Each of the others ends on hearing that a peer has stopped: the source, or (when its news
    // came first) the other follower, which had stopped on the source's.
    const auto heardAPeer = [&](const char* self, const char* other) {
      const std::string& why = r.find(self)->reason;
      return why == "process 'source' stopped" || why == std::string("process '") + other + "' stopped";
    };
    EXPECT_TRUE(heardAPeer("sink", "failer")) << r.find("sink")->reason;
    EXPECT_TRUE(heardAPeer("failer", "sink")) << r.find("failer")->reason;
    // The reports of the three processes, merged: every component once, with its process.
    ASSERT_EQ(r.components.size(), 4u);
    const ComponentReport* counter = component(r, "counter");
    ASSERT_NE(counter, nullptr);
    EXPECT_EQ(counter->process, "source");
    EXPECT_EQ(counter->state, LifecycleState::kFinished);
    EXPECT_EQ(counter->cycles, 150u);
    EXPECT_EQ(counter->writes, 150u);
    const ComponentReport* scale = component(r, "scale");
    ASSERT_NE(scale, nullptr);
    EXPECT_EQ(scale->process, "sink");
    EXPECT_EQ(scale->type, "toy_scale");
    EXPECT_GT(scale->cycles, 0u);
    EXPECT_LE(scale->cycles, 150u);
    EXPECT_EQ(component(r, "logger")->process, "sink");
    EXPECT_EQ(component(r, "fail")->process, "failer");
    EXPECT_EQ(r.formatReasons(), "  source: process 'source' component 'counter' has finished\n"
                                 "  sink: " + r.find("sink")->reason + "\n"
                                 "  failer: " + r.find("failer")->reason + "\n");
    // result() has removed the report files.
    for (const char* p : {"source", "sink", "failer"}) EXPECT_FALSE(std::filesystem::exists(s.reportFile(p)));
  }
  EXPECT_FALSE(std::filesystem::exists(dir)) << "the private directory outlived the supervisor";
}

TEST(Supervisor, AProcessThatDiesIsNamedAndTheOthersAreStopped) {
  Supervisor s;
  startDeployment(s, 151, {"counter.stop_after=0"});  // runs until stopped
  letItRun(s, 4.0);
  const pid_t victim = s.pid("sink");
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  const auto t0 = Clock::now();
  ASSERT_EQ(s.wait(30.0), Supervisor::WaitResult::kEnded);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 10.0);
  const SupervisorResult r = s.result();
  ASSERT_EQ(r.failures.size(), 1u) << failures(r);
  EXPECT_EQ(r.failures[0], "process 'sink' failed (killed by signal 9 (Killed))");
  EXPECT_TRUE(killedBy(r.find("sink")->wait_status, SIGKILL));
  EXPECT_FALSE(r.find("sink")->has_report);
  EXPECT_EQ(r.find("sink")->reason, "no report (killed by signal 9 (Killed))");
  // The others were sent SIGTERM and stopped cleanly, each with its report.
  for (const char* p : {"source", "failer"}) EXPECT_TRUE(stoppedCleanly(*r.find(p)));
  EXPECT_GT(component(r, "counter")->cycles, 100u);  // it ran ~4 s at 500 Hz
  EXPECT_EQ(component(r, "scale"), nullptr);          // its report died with it
}

// The failer's onCleanup never returns: its process gives up stopping after the deployment's
// stop_timeout (2 s in the file) by itself, says so and exits 1, long before the supervisor's own
// SIGKILL (10 s after SIGTERM here).
TEST(Supervisor, AProcessWhoseStopHangsExitsAfterTheDeploymentsStopTimeout) {
  Supervisor s;
  startDeployment(s, 155, {"counter.stop_after=100", "fail.fail_in=cleanup"});
  ASSERT_EQ(s.wait(60.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult r = s.result();
  const ProcessOutcome& failer = *r.find("failer");
  EXPECT_TRUE(exitedWith(failer.wait_status, 1)) << describeExit(failer.wait_status);  // not SIGKILL
  EXPECT_FALSE(failer.has_report);  // it exits without its cleanup, the report included
  ASSERT_FALSE(r.failures.empty());
  EXPECT_EQ(r.failures[0], "process 'failer' failed (exit status 1)") << failures(r);
  for (const char* p : {"source", "sink"}) EXPECT_TRUE(exitedWith(r.find(p)->wait_status, 0)) << p;
}

TEST(Supervisor, AComponentThatFailsFailsItsProcessAndIsNamed) {
  Supervisor s;
  startDeployment(s, 152, {"counter.stop_after=0", "fail.fail_in=update"});
  ASSERT_EQ(s.wait(60.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult r = s.result();
  auto has = [&](const std::string& head) {
    for (const std::string& f : r.failures)
      if (f.rfind(head, 0) == 0) return true;
    return false;
  };
  EXPECT_TRUE(has("process 'failer' failed (exit status 1)")) << failures(r);
  EXPECT_TRUE(has("process 'failer' component 'fail' (toy_fail) failed: update() returned an error at cycle "))
      << failures(r);
  EXPECT_TRUE(exitedWith(r.find("failer")->wait_status, 1));
  EXPECT_EQ(component(r, "fail")->state, LifecycleState::kError);
  // The others stopped, each with its report: cleanly (SIGTERM, or a peer stopped), or first on
  // hearing of the failure over DDS (exit 1, their reason names it: a follower, not a failure).
  for (const char* p : {"source", "sink"}) {
    const ProcessOutcome& o = *r.find(p);
    EXPECT_TRUE(o.has_report) << p;
    if (exitedWith(o.wait_status, 0)) {
      EXPECT_TRUE(stoppedCleanly(o));
    } else {
      EXPECT_TRUE(exitedWith(o.wait_status, 1)) << p << ": " << describeExit(o.wait_status);
      EXPECT_EQ(o.reason.rfind("process 'failer' failed", 0), 0u) << p << ": " << o.reason;
      // A follower is a failure of its own only when it ended before the failer did, and then
      // its failure names the failer.
      for (const std::string& f : r.failures)
        if (f.rfind("process '" + std::string(p) + "'", 0) == 0) {
          EXPECT_NE(f.find(": process 'failer' failed"), std::string::npos) << failures(r);
        }
    }
  }
}

TEST(Supervisor, RequestStopEndsEveryProcessWithoutAFailure) {
  Supervisor s;
  startDeployment(s, 153, {"counter.stop_after=0"});
  letItRun(s, 3.0);
  s.requestStop();
  ASSERT_EQ(s.wait(30.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult r = s.result();
  EXPECT_TRUE(r.ok()) << failures(r);
  EXPECT_TRUE(r.stop_requested);
  for (const ProcessOutcome& p : r.processes) EXPECT_TRUE(stoppedCleanly(p));
  EXPECT_EQ(component(r, "counter")->state, LifecycleState::kActive);
}

TEST(Supervisor, AFailureFoundOutsideStopsTheOthers) {
  // What a liveliness or deadline monitor will do: declare a process failed.
  Supervisor s;
  startDeployment(s, 154, {"counter.stop_after=0"});
  letItRun(s, 3.0);
  s.fail("sink", "no liveliness for 2 s");
  ASSERT_EQ(s.wait(30.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult r = s.result();
  ASSERT_EQ(r.failures.size(), 1u) << failures(r);
  EXPECT_EQ(r.failures[0], "process 'sink' failed (no liveliness for 2 s)");
  for (const ProcessOutcome& p : r.processes) EXPECT_TRUE(stoppedCleanly(p));
}

TEST(Supervisor, AProcessThatIgnoresSigtermIsKilledAfterTheStopTimeout) {
  SupervisorOptions o;
  o.stop_timeout = 1.0;
  Supervisor s(o);
  // SIGTERM ignored across exec: only SIGKILL ends it.
  s.start("stubborn", "/bin/sh", {"sh", "-c", "trap '' TERM; exec sleep 60"});
  s.start("quitter", "/bin/sh", {"sh", "-c", "sleep 0.5; exit 3"});
  const auto t0 = Clock::now();
  ASSERT_EQ(s.wait(30.0), Supervisor::WaitResult::kEnded);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GT(took, 1.5);  // 0.5 s, then the 1 s stop timeout
  EXPECT_LT(took, 5.0);
  const SupervisorResult r = s.result();
  ASSERT_EQ(r.failures.size(), 2u) << failures(r);
  EXPECT_EQ(r.failures[0], "process 'quitter' failed (exit status 3)");
  EXPECT_EQ(r.failures[1], "process 'stubborn' did not stop within 1 s of SIGTERM: killed");
  EXPECT_TRUE(exitedWith(r.find("quitter")->wait_status, 3));
  EXPECT_TRUE(killedBy(r.find("stubborn")->wait_status, SIGKILL));
  EXPECT_EQ(r.find("quitter")->reason, "no report (exit status 3)");
  EXPECT_TRUE(r.components.empty());
}

TEST(Supervisor, AnExecutableThatCannotStartIsAFailedProcess) {
  Supervisor s;
  s.start("ghost", "/no/such/program", {"ghost"});
  s.start("sleeper", "/bin/sleep", {"sleep", "60"});
  EXPECT_THROW(s.start("ghost", "/bin/true", {"true"}), std::runtime_error);  // the name is taken
  ASSERT_EQ(s.wait(15.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult r = s.result();
  ASSERT_GE(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0], "process 'ghost' failed (exit status 127)");
  // sleep does not handle SIGTERM: it died of it, which is a failure of its own.
  EXPECT_TRUE(killedBy(r.find("sleeper")->wait_status, SIGTERM));
}

TEST(Supervisor, DestroyingItKillsWhatStillRuns) {
  pid_t pid = -1;
  {
    Supervisor s;
    s.start("sleeper", "/bin/sleep", {"sleep", "60"});
    pid = s.pid("sleeper");
    ASSERT_EQ(s.wait(0.2), Supervisor::WaitResult::kTimeout);
  }
  EXPECT_EQ(kill(pid, 0), -1) << "the child outlived its supervisor";
}

// The files of /dev/shm.
std::set<std::string> shmFiles() {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) names.insert(e.path().filename().string());
  return names;
}

// The files of /dev/shm that process `pid` has mapped, as the kernel lists them (an independent
// account of what the process uses, whatever the names say).
std::set<std::string> mappedBy(pid_t pid) {
  std::set<std::string> names;
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find("/dev/shm/");
    if (at == std::string::npos) continue;
    std::string name = line.substr(at + 9);
    if (const auto del = name.find(" (deleted)"); del != std::string::npos) name.erase(del);
    names.insert(name);
  }
  return names;
}

// The data-sharing segments whose name says that `pid` made them.
std::set<std::string> dataSharingOf(pid_t pid) {
  std::set<std::string> names;
  for (const std::string& n : shmFiles())
    if (dataSharingOwnerPid16(n) == (pid & 0xffff)) names.insert(n);
  return names;
}

TEST(Supervisor, AKilledProcessLeavesNoSharedMemoryAndALivePeersFilesStay) {
  // Two deployments: `victim` loses a process to SIGKILL, `peer` runs on meanwhile (another domain).
  Supervisor peer, victim;
  startDeployment(peer, 161, {"counter.stop_after=0"});
  startDeployment(victim, 160, {"counter.stop_after=0"});
  letItRun(victim, 4.0);
  ASSERT_EQ(peer.wait(0.0), Supervisor::WaitResult::kTimeout);
  const pid_t sink = victim.pid("sink");
  // The sink's segments: data-sharing ones by their name, checked against what the kernel says it
  // maps; the SHM transport's by its maps (each with its "_el" lock file).
  const std::set<std::string> mapped = mappedBy(sink);
  const std::set<std::string> own_ds = dataSharingOf(sink);
  ASSERT_FALSE(own_ds.empty()) << "the sink made no data-sharing segment: nothing to test";
  for (const std::string& n : own_ds) EXPECT_EQ(mapped.count(n), 1u) << n << " is named after the sink but not mapped by it";
  std::set<std::string> own_shm;
  for (const std::string& n : mapped)
    if (n.rfind("fastrtps_", 0) == 0 && n.rfind("fastrtps_port", 0) != 0) own_shm.insert(n);
  ASSERT_FALSE(own_shm.empty()) << "the sink has no SHM-transport segment mapped";
  // The live peer's files, which must survive.
  std::set<std::string> peer_files;
  for (const char* p : {"source", "sink", "failer"})
    for (const std::string& n : mappedBy(peer.pid(p))) peer_files.insert(n);
  for (const char* p : {"source", "sink", "failer"})
    for (const std::string& n : dataSharingOf(peer.pid(p))) peer_files.insert(n);
  ASSERT_FALSE(peer_files.empty());

  ASSERT_EQ(kill(sink, SIGKILL), 0);
  ASSERT_EQ(victim.wait(30.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult r = victim.result();
  const std::set<std::string> after = shmFiles();
  // Every process of the peer must still be alive here (not a zombie), else its files went with it.
  for (const char* p : {"source", "sink", "failer"}) {
    std::ifstream stat("/proc/" + std::to_string(peer.pid(p)) + "/stat");
    std::string pid, comm, state;
    stat >> pid >> comm >> state;
    ASSERT_TRUE(stat && state != "Z") << "the peer's process '" << p << "' ended during the test: nothing to compare";
  }
  const std::vector<std::string>& removed = r.find("sink")->shm_removed;
  for (const std::string& n : own_ds) {
    EXPECT_EQ(after.count(n), 0u) << n << " outlived the sink";
    EXPECT_NE(std::find(removed.begin(), removed.end(), n), removed.end()) << n;
  }
  for (const std::string& n : own_shm) {
    EXPECT_EQ(after.count(n), 0u) << n << " outlived the sink";
    EXPECT_EQ(after.count(n + "_el"), 0u) << n << "_el outlived the sink";
  }
  for (const std::string& n : peer_files) EXPECT_EQ(after.count(n), 1u) << "a live process's " << n << " was removed";
  for (const std::string& n : removed) EXPECT_EQ(peer_files.count(n), 0u) << n;
  // The peer still runs, and stops cleanly.
  ASSERT_EQ(peer.wait(0.0), Supervisor::WaitResult::kTimeout);
  peer.requestStop();
  ASSERT_EQ(peer.wait(30.0), Supervisor::WaitResult::kEnded);
  const SupervisorResult peer_result = peer.result();
  for (const ProcessOutcome& p : peer_result.processes) EXPECT_TRUE(stoppedCleanly(p)) << p.reason << "\n" << failures(peer_result);
}

TEST(ShmCleanup, TheOwnerOfADataSharingSegmentIsReadFromItsGuidPrefix) {
  // Fast DDS 2.x GuidUtils: vendor 01.0f, host id (2 bytes), pid & 0xffff little endian, random.
  EXPECT_EQ(dataSharingOwnerPid16("fast_datasharing_01.0f.78.fd.0c.0a.b5.f2.00.00.00.00_0.0.1.4"), 0x0a0c);
  EXPECT_EQ(dataSharingOwnerPid16("fastrtps_0d9a17cf09fc9d44"), -1);
  EXPECT_EQ(dataSharingOwnerPid16("fast_datasharing_01.0f"), -1);
}

// Sets the modification time of `path` `seconds` back.
void age(const std::string& path, int seconds) {
  const std::time_t t = std::time(nullptr) - seconds;
  struct utimbuf times {t, t};
  ASSERT_EQ(utime(path.c_str(), &times), 0) << path;
}

// removeStaleShm on a scratch directory of made-up files, each old enough (2 s) unless said:
// what a dead process left goes, what a live one holds stays (its lock held, its pid alive), and
// nothing younger than the settle time goes.
TEST(ShmCleanup, RemoveStaleShmTakesWhatTheDeadLeftAndNothingOfTheLiving) {
  TemporaryDirectory dir("singularis-shm");
  const std::string d = dir.path() + "/";
  const auto make = [&](const std::string& n, int seconds_old = 2) {
    std::ofstream(d + n) << "x";
    if (seconds_old > 0) age(d + n, seconds_old);
  };
  // 16 low pid bits that no live process has.
  int dead16 = -1;
  for (int c = 0xfff0; c > 0x1000 && dead16 < 0; --c) {
    bool used = false;
    for (long p = c; p < 4194304 && !used; p += 65536) used = kill(static_cast<pid_t>(p), 0) == 0 || errno == EPERM;
    if (!used) dead16 = c;
  }
  ASSERT_GT(dead16, 0);
  const auto ds = [](int pid16, const char* entity) {
    char b[128];
    std::snprintf(b, sizeof b, "fast_datasharing_01.0f.aa.bb.%02x.%02x.11.22.33.44.55.66_%s", pid16 & 0xff,
                  (pid16 >> 8) & 0xff, entity);
    return std::string(b);
  };
  const int mine16 = getpid() & 0xffff;
  make(ds(dead16, "0.0.1.3"));
  make(ds(mine16, "0.0.1.3"));
  make("fastrtps_00000000000000aa");  // a dead segment: its lock is free
  make("fastrtps_00000000000000aa_el");
  make("fastrtps_00000000000000bb");  // a live one: its lock held (here by this process)
  make("fastrtps_00000000000000bb_el");
  make("fastrtps_00000000000000cc", 0);  // being made: its lock not taken yet, but too young
  make("fastrtps_00000000000000cc_el", 0);
  make("fastrtps_port7411");  // a dead port, with its locks and mutex
  make("fastrtps_port7411_el");
  make("fastrtps_port7411_sl");
  make("sem.fastrtps_port7411_mutex");
  make("fastrtps_port7413");  // a live port: one listener holds its shared lock
  make("fastrtps_port7413_el");
  make("fastrtps_port7413_sl");
  make("sem.fastrtps_port7413_mutex");
  make("sem.fastrtps_port7415_mutex");  // a mutex whose port is gone: left (it may be a port being made)
  make("fastrtps_port7417");  // a port with no lock file: left (a live listener's port can look so)
  make("sem.fastrtps_port7417_mutex");
  make("unrelated_file");
  const int held_el = open((d + "fastrtps_00000000000000bb_el").c_str(), O_RDONLY);
  const int held_sl = open((d + "fastrtps_port7413_sl").c_str(), O_RDONLY);
  ASSERT_EQ(flock(held_el, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(flock(held_sl, LOCK_SH | LOCK_NB), 0);
  // The locks are held by another process in real use: a child holds them too (flock is per
  // open file description; ours would let our own test-and-lock pass).
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    pause();
    _exit(0);
  }
  close(held_el);
  close(held_sl);
  const std::vector<std::string> removed = removeStaleShm(dir.path(), 1.0);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  const std::set<std::string> got(removed.begin(), removed.end());
  const std::set<std::string> want = {ds(dead16, "0.0.1.3"),   "fastrtps_00000000000000aa",   "fastrtps_00000000000000aa_el",
                                      "fastrtps_port7411",      "fastrtps_port7411_el",        "fastrtps_port7411_sl",
                                      "sem.fastrtps_port7411_mutex"};
  EXPECT_EQ(got, want);
  std::set<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) left.insert(e.path().filename().string());
  const std::set<std::string> stay = {ds(mine16, "0.0.1.3"),      "fastrtps_00000000000000bb", "fastrtps_00000000000000bb_el",
                                      "fastrtps_00000000000000cc", "fastrtps_00000000000000cc_el", "fastrtps_port7413",
                                      "fastrtps_port7413_el",     "fastrtps_port7413_sl",     "sem.fastrtps_port7413_mutex",
                                      "unrelated_file", ".lock" /* the TemporaryDirectory's own */,
                                      "sem.fastrtps_port7415_mutex", "fastrtps_port7417", "sem.fastrtps_port7417_mutex"};
  EXPECT_EQ(left, stay);
}

// Before an exit without cleanup a process removes its own files: its data-sharing segments, the
// segments and ports whose exclusive lock it holds (per /proc/locks); not a port it shares, not a
// live other process's segment.
TEST(ShmCleanup, BeforeAForcedExitAProcessRemovesItsOwnFiles) {
  TemporaryDirectory dir("singularis-shm");
  const std::string d = dir.path() + "/";
  const auto make = [&](const std::string& n) {
    std::ofstream(d + n) << "x";
    age(d + n, 2);
  };
  char own[128];
  const int me = getpid() & 0xffff;
  std::snprintf(own, sizeof own, "fast_datasharing_01.0f.aa.bb.%02x.%02x.11.22.33.44.55.66_0.0.1.3", me & 0xff,
                (me >> 8) & 0xff);
  make(own);
  for (const char* n : {"fastrtps_00000000000000dd", "fastrtps_00000000000000dd_el", "fastrtps_00000000000000ee",
                        "fastrtps_00000000000000ee_el", "fastrtps_port7421", "fastrtps_port7421_el",
                        "sem.fastrtps_port7421_mutex", "fastrtps_port7400", "fastrtps_port7400_sl",
                        "sem.fastrtps_port7400_mutex"})
    make(n);
  const int mine_segment = open((d + "fastrtps_00000000000000dd_el").c_str(), O_RDONLY);
  const int mine_port = open((d + "fastrtps_port7421_el").c_str(), O_RDONLY);
  const int shared_port = open((d + "fastrtps_port7400_sl").c_str(), O_RDONLY);
  ASSERT_EQ(flock(mine_segment, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(flock(mine_port, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(flock(shared_port, LOCK_SH | LOCK_NB), 0);
  // Another live process holds segment ee.
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t other = fork();
  ASSERT_GE(other, 0);
  if (other == 0) {
    const int fd = open((d + "fastrtps_00000000000000ee_el").c_str(), O_RDONLY);
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) _exit(1);
    if (write(ready[1], "x", 1) != 1) _exit(1);
    pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  const std::vector<std::string> removed = removeShmBeforeForcedExit(dir.path());
  kill(other, SIGKILL);
  waitpid(other, nullptr, 0);
  close(mine_segment);
  close(mine_port);
  close(shared_port);
  close(ready[0]);
  close(ready[1]);
  EXPECT_EQ(std::set<std::string>(removed.begin(), removed.end()),
            (std::set<std::string>{own, "fastrtps_00000000000000dd", "fastrtps_00000000000000dd_el", "fastrtps_port7421",
                                   "fastrtps_port7421_el", "sem.fastrtps_port7421_mutex"}));
}

TEST(TemporaryDirectory, OneLeftByAKilledProcessIsRemovedByTheNextAndALiveOneStays) {
  TemporaryDirectory base("singularis-test");
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  setenv("TMPDIR", base.path().c_str(), 1);
  // A child makes its directory, says where, and is killed with SIGKILL: the directory stays.
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    TemporaryDirectory mine("singularis-stale");
    const std::string line = mine.path() + "\n";
    if (write(fds[1], line.data(), line.size()) < 0) _exit(1);
    pause();
    _exit(0);
  }
  close(fds[1]);
  std::string killed;
  char ch;
  while (read(fds[0], &ch, 1) == 1 && ch != '\n') killed += ch;
  close(fds[0]);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int st = 0;
  ASSERT_EQ(waitpid(child, &st, 0), child);
  ASSERT_TRUE(std::filesystem::is_directory(killed)) << killed;
  std::string live;
  {
    TemporaryDirectory alive("singularis-stale");  // held by this process: never removed
    live = alive.path();
    const std::string unlocked = base.path() + "/singularis-stale-NOLOCK";  // not ours to judge
    std::filesystem::create_directory(unlocked);
    age(killed + "/.lock", 10);
    age(live + "/.lock", 10);
    TemporaryDirectory next("singularis-stale");
    EXPECT_FALSE(std::filesystem::exists(killed)) << "the killed process's directory outlived the next one's start";
    EXPECT_TRUE(std::filesystem::is_directory(live)) << "a live process's directory was removed";
    EXPECT_TRUE(std::filesystem::is_directory(unlocked));
    // A lock younger than 5 s may be one being made: left alone.
    std::filesystem::create_directory(base.path() + "/singularis-stale-YOUNG1");
    std::ofstream(base.path() + "/singularis-stale-YOUNG1/.lock");
    TemporaryDirectory again("singularis-stale");
    EXPECT_TRUE(std::filesystem::is_directory(base.path() + "/singularis-stale-YOUNG1"));
  }
  EXPECT_FALSE(std::filesystem::exists(live));
  if (old) setenv("TMPDIR", saved.c_str(), 1); else unsetenv("TMPDIR");
}

TEST(ProcessReport, RoundTripsEveryField) {
  std::string gone;
  {
    TemporaryDirectory t("singularis-test");
    gone = t.path();
    EXPECT_TRUE(std::filesystem::is_directory(gone));
    writeProcessReport(gone + "/left.json", {}, "a file left inside");
  }
  EXPECT_FALSE(std::filesystem::exists(gone)) << "a temporary directory with a file in it was not removed";
  TemporaryDirectory tmp("singularis-test");
  ComponentReport c;
  c.name = "plant";
  c.type = "ode_plant";
  c.process = "main";
  c.state = LifecycleState::kError;
  c.cycles = 4001;
  c.exec_median = 1.5e-6;
  c.exec_p99 = 2.5e-6;
  c.exec_max = 3e-5;
  c.jitter_median = 1e-7;
  c.jitter_p99 = 2e-7;
  c.jitter_max = 3e-7;
  c.deadline_misses = 2;
  c.missed_cycles = 3;
  c.update_errors = 1;
  c.writes = 4000;
  c.write_failures = 4;
  c.samples_received = 12000;
  c.samples_overwritten = 5;
  c.last_cycle = 4000;
  c.activations = 2;
  c.group = "controllers";
  c.state_since_cycle = 3999;
  c.active_since_cycle = 2000;
  c.error = "update() returned an error at cycle 3999";
  c.counters = {{"steps", 4000.0}, {"saturated", 0.5}};
  const std::string file = tmp.path() + "/r.json";
  writeProcessReport(file, {c}, "stopped by SIGTERM");
  const ProcessReport back = readProcessReport(file);
  EXPECT_EQ(back.reason, "stopped by SIGTERM");
  ASSERT_EQ(back.components.size(), 1u);
  const ComponentReport& b = back.components[0];
  EXPECT_EQ(formatReport({b}), formatReport({c}));
  EXPECT_EQ(b.state, c.state);
  EXPECT_EQ(b.samples_overwritten, 5u);
  EXPECT_EQ(b.state_since_cycle, 3999u);
  EXPECT_EQ(b.active_since_cycle, 2000u);
  EXPECT_EQ(b.group, "controllers");
  EXPECT_EQ(b.error, c.error);
  EXPECT_EQ(b.counters, c.counters);
  EXPECT_EQ(b.exec_max, c.exec_max);
  EXPECT_FALSE(std::filesystem::exists(file + ".tmp"));
  EXPECT_THROW(readProcessReport(tmp.path() + "/none.json"), std::runtime_error);
}

// ---- parameter roles and overrides ----

class ResultWriter final : public Component {
 public:
  ResultWriter() {
    declareParameter(gain_, "gain", 1.0, "a number", Range<double>::between(0.0, 10.0));
    declareParameter(out_, "out", std::string(), "the run's result", ParameterRole::kResultFile);
  }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }

 private:
  Parameter<double> gain_;
  Parameter<std::string> out_;
};

class TwoResults final : public Component {
 public:
  TwoResults() {
    declareParameter(a_, "a", std::string(), "one", ParameterRole::kResultFile);
    declareParameter(b_, "b", std::string(), "two", ParameterRole::kResultFile);
  }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }

 private:
  Parameter<std::string> a_, b_;
};

const char* kRoleDeployment = R"(<?xml version="1.0"?>
<deployment name="roles" domain="150" time_mode="realtime">
  <process name="one">
    <component type="test_result_writer" name="writer">
      <trigger period="0.01"/>
      <param name="gain" value="2"/>
    </component>
  </process>
  <process name="two">
    <component type="test_result_writer" name="second">
      <trigger period="0.01"/>
    </component>
  </process>
</deployment>
)";

TEST(ParameterRole, IsFoundByRoleWhateverTheTypeAndParameterName) {
  ComponentRegistry reg;
  reg.add<ResultWriter>("test_result_writer", "declares a result file");
  ValidationResult v = validateDeploymentText(kRoleDeployment, "/tmp/roles.xml", reg);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();
  const auto all = parametersWithRole(v.deployment, reg, ParameterRole::kResultFile);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].process, "one");
  EXPECT_EQ(all[0].component, "writer");
  EXPECT_EQ(all[0].type, "test_result_writer");
  EXPECT_EQ(all[0].parameter, "out");
  EXPECT_EQ(all[1].component, "second");
  const auto two = parametersWithRole(v.deployment, reg, ParameterRole::kResultFile, "two");
  ASSERT_EQ(two.size(), 1u);
  EXPECT_EQ(two[0].component, "second");
  EXPECT_TRUE(parametersWithRole(v.deployment, reg, ParameterRole::kResultFile, "nowhere").empty());
  EXPECT_STREQ(toString(ParameterRole::kResultFile), "result file");
  // A component declares a role once.
  try {
    TwoResults t;
    FAIL() << "two result files were accepted";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "parameter 'b': parameter 'a' already has the role result file");
  }
}

TEST(ParameterOverride, IsCheckedLikeAParamAndReplacesOrAdds) {
  ComponentRegistry reg;
  reg.add<ResultWriter>("test_result_writer", "declares a result file");
  ValidationResult v = validateDeploymentText(kRoleDeployment, "/tmp/roles.xml", reg);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();
  Deployment& d = v.deployment;

  const ParameterOverride o = parseParameterOverride("writer.gain=3.5");
  EXPECT_EQ(o.component, "writer");
  EXPECT_EQ(o.parameter, "gain");
  EXPECT_EQ(o.value, "3.5");
  const ParameterOverride dotted = parseParameterOverride("arm.left.out=/tmp/a.b=c");
  EXPECT_EQ(dotted.component, "arm.left");
  EXPECT_EQ(dotted.parameter, "out");
  EXPECT_EQ(dotted.value, "/tmp/a.b=c");
  for (const char* bad : {"writer", "writer.gain", "writer.=1", ".gain=1", "gain=1"}) {
    try {
      parseParameterOverride(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const OverrideError& e) {
      EXPECT_EQ(std::string(e.what()), "'" + std::string(bad) + "': expected COMPONENT.PARAMETER=VALUE");
    }
  }

  applyParameterOverride(d, reg, o);  // replaces the file's <param name="gain" value="2"/>
  const ComponentSpec* writer = d.findComponent("writer");
  ASSERT_EQ(writer->params.size(), 1u);
  EXPECT_EQ(writer->params[0].name, "gain");
  EXPECT_EQ(writer->params[0].value, "3.5");
  applyParameterOverride(d, reg, {"second", "out", "/tmp/result.json"});  // adds one
  const ComponentSpec* second = d.findComponent("second");
  ASSERT_EQ(second->params.size(), 1u);
  EXPECT_EQ(second->params[0].value, "/tmp/result.json");

  auto message = [&](const ParameterOverride& bad) {
    try {
      applyParameterOverride(d, reg, bad);
    } catch (const OverrideError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({"third", "gain", "1"}), "/tmp/roles.xml: third.gain=1: no component 'third' (its components: writer, second)");
  EXPECT_EQ(message({"writer", "gian", "1"}),
            "/tmp/roles.xml: writer.gian=1: component 'writer' (test_result_writer) has no parameter 'gian' (its "
            "parameters: gain, out)");
  EXPECT_EQ(message({"writer", "gain", "1o0"}),
            "/tmp/roles.xml: writer.gain=1o0: component 'writer' parameter 'gain': '1o0' is not a number");
  EXPECT_EQ(message({"writer", "gain", "12"}),
            "/tmp/roles.xml: writer.gain=12: component 'writer' parameter 'gain': 12 is out of range [0, 10]");
  EXPECT_EQ(writer->params[0].value, "3.5");  // a refused override changes nothing
}

}  // namespace
