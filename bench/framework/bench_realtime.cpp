// bench_realtime: the whole robot graph in realtime mode at 1 kHz, against this machine's floor.
//
//  1. The floor: a bare clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) loop at 1 kHz in one
//     thread, nothing else running: wake-up lateness (wake - target) and period jitter
//     (|interval - 1 ms|), p50 / p99 / max.
//  2. The graph (the structure of deploy/wrist-crossing.xml, built here as XML text): ode_plant with
//     a periodic trigger of 1 ms, kinematics, region_detector, trajectory and osc_controller
//     data-triggered, time_mode="realtime", rt_state / rt_command profiles and intra-process
//     delivery off, in one process, for --seconds of wall time (the plant's `duration`). An
//     independent raw Fast DDS reader in this process (its own participant, `monitor` profile,
//     WaitSet-driven) timestamps every JointState and every JointTorqueCommand it receives.
//     Measured: the plant's JointState.status counts (PLANT_REPEATED: no fresh command when the
//     plant's period came; PLANT_HOLD_TIMEOUT: none for command_timeout), states lost, period
//     jitter of the state topic at the monitor, the state -> command latency of the loop (command
//     of cycle k arrival minus state k arrival), and the runtime's own report (the plant's wake-up
//     lateness, missed cycles and deadline misses, each component's counters).
//
//   bench_realtime [--seconds S] [--floor-seconds S] [--scenario NAME] [--law LAW] [--domain D]
//                  [--fifo PRIO] [--executor shared|dedicated]
//   (BENCH_REALTIME_SECONDS in the environment sets the default of --seconds; default 60.)
#include "bench_common.hpp"

#include "singularis/framework/runtime.hpp"
#include "singularis/msg/JointState.h"
#include "singularis/msg/JointStatePubSubTypes.h"
#include "singularis/msg/JointTorqueCommand.h"
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>

namespace {

using namespace singularis::framework;
namespace msg = singularis::msg;
namespace fdds = bench::fdds;

struct Options {
  double seconds = 60.0;
  double floor_seconds = -1.0;  // < 0: same as seconds
  std::string scenario = "wrist-crossing";
  std::string law = "paper";
  int domain = 62;
  int fifo = 0;  // SCHED_FIFO priority of every component thread, the monitor and the floor loop
  std::string executor = "shared";  // as the shipped deployments; "dedicated": a thread per component
};

constexpr std::int64_t kPeriodNs = 1000000;  // 1 kHz
constexpr std::uint64_t kWarmupCycles = 100;  // first cycles not counted (the loop closing)

struct FloorResult {
  bench::Summary lateness, jitter;
};

FloorResult runFloor(double seconds, int fifo) {
  const std::size_t n = static_cast<std::size_t>(seconds * 1e9 / static_cast<double>(kPeriodNs));
  std::vector<std::int64_t> wake(n, 0);
  std::string err;
  std::thread t([&] {
    err = bench::setFifo(fifo);
    const std::int64_t epoch = bench::monotonicNs() + 10 * kPeriodNs;
    for (std::size_t k = 0; k < n; ++k) {
      bench::sleepUntilNs(epoch + static_cast<std::int64_t>(k) * kPeriodNs);
      wake[k] = bench::monotonicNs() - (epoch + static_cast<std::int64_t>(k) * kPeriodNs);
    }
  });
  t.join();
  if (!err.empty()) std::cerr << "bench_realtime: floor loop: " << err << "\n";
  std::vector<std::int64_t> jitter;
  jitter.reserve(n);
  for (std::size_t k = 1; k < n; ++k) jitter.push_back(std::llabs(wake[k] - wake[k - 1]));  // |interval - period|
  return {bench::summarize(wake), bench::summarize(jitter)};
}

std::string deploymentXml(const Options& o) {
  const std::string data = BENCH_DATA_DIR;
  const std::string scenario = data + "/deploy/scenarios/" + o.scenario + ".xml";
  const std::string sched =
      o.fifo > 0 ? "      <scheduling priority=\"" + std::to_string(o.fifo) + "\" policy=\"fifo\"/>\n" : "";
  auto param = [](const std::string& n, const std::string& v) {
    return "      <param name=\"" + n + "\" value=\"" + v + "\"/>\n";
  };
  auto in = [](const std::string& p, const std::string& t, const std::string& q) {
    return "      <input port=\"" + p + "\" topic=\"" + t + "\" qos=\"" + q + "\"/>\n";
  };
  auto out = [](const std::string& p, const std::string& t, const std::string& q) {
    return "      <output port=\"" + p + "\" topic=\"" + t + "\" qos=\"" + q + "\"/>\n";
  };
  std::ostringstream duration;
  duration << o.seconds;
  std::string x = "<deployment name=\"bench_realtime\" domain=\"" + std::to_string(o.domain) +
                  "\" time_mode=\"realtime\" match_timeout=\"20\">\n"
                  "  <profiles file=\"" BENCH_PROFILES_DIR "/no-intraprocess.xml\"/>\n"
                  "  <profiles file=\"" BENCH_PROFILES_DIR "/singularis-qos.xml\"/>\n"
                  "  <plugin library=\"singularis_components\"/>\n"
                  "  <param name=\"scenario\" value=\"" + scenario + "\"/>\n"
                  "  <topic name=\"joint_state\" type=\"JointState\"/>\n"
                  "  <topic name=\"model_state\" type=\"ModelState\"/>\n"
                  "  <topic name=\"region_state\" type=\"RegionState\"/>\n"
                  "  <topic name=\"task_reference\" type=\"TaskReference\"/>\n"
                  "  <topic name=\"torque\" type=\"JointTorqueCommand\" command=\"true\"/>\n"
                  "  <process name=\"main\" participant_profile=\"singularis_participant\" executor=\"" + o.executor + "\">\n";
  // On the shared executor the data-triggered components have no thread of their own to schedule.
  const std::string dsched = o.executor == "shared" ? std::string() : sched;
  x += "    <component type=\"ode_plant\" name=\"plant\">\n      <trigger period=\"0.001\"/>\n" + sched +
       param("duration", duration.str()) +
       in("cmd", "torque", "rt_command") + out("state", "joint_state", "rt_state") + "    </component>\n";
  x += "    <component type=\"kinematics\" name=\"kinematics\">\n      <trigger inputs=\"state\"/>\n" + dsched +
       in("state", "joint_state", "rt_state") + out("model", "model_state", "rt_state") + "    </component>\n";
  x += "    <component type=\"region_detector\" name=\"regions\">\n      <trigger inputs=\"model\"/>\n" + dsched +
       in("model", "model_state", "rt_state") + out("regions", "region_state", "rt_state") +
       "    </component>\n";
  x += "    <component type=\"trajectory\" name=\"trajectory\">\n      <trigger inputs=\"model regions\"/>\n" + dsched +
       in("model", "model_state", "rt_state") + in("regions", "region_state", "rt_state") +
       in("command", "torque", "rt_command") +
       out("ref", "task_reference", "rt_state") + "    </component>\n";
  x += "    <component type=\"osc_controller\" name=\"controller\">\n      <trigger inputs=\"model regions ref\"/>\n" +
       dsched + param("law", o.law) + in("model", "model_state", "rt_state") +
       in("regions", "region_state", "rt_state") + in("ref", "task_reference", "rt_state") +
       out("cmd", "torque", "rt_command") + "    </component>\n";
  return x + "  </process>\n</deployment>\n";
}

// What the monitor saw, indexed by cycle (preallocated; written by the monitor threads only).
struct Observed {
  std::vector<std::int64_t> state_arrival, cmd_arrival;  // 0: not seen
  std::vector<std::uint16_t> status;
  std::atomic<std::uint64_t> states{0}, cmds{0}, beyond{0};
  std::atomic<std::uint64_t> last_state{0};
};

void printRow(const char* what, const bench::Summary& s, double unit, const char* unit_name) {
  std::printf("  %-44s %10.1f %10.1f %10.1f  %s  (n=%zu)\n", what, s.p50 / unit, s.p99 / unit, s.max / unit, unit_name,
              s.n);
}

int run(const Options& o) {
  // 1. The floor, alone on the machine.
  const double floor_s = o.floor_seconds < 0 ? o.seconds : o.floor_seconds;
  std::printf("floor: bare clock_nanosleep 1 kHz loop for %.0f s ...\n", floor_s);
  std::fflush(stdout);
  const FloorResult fl = runFloor(floor_s, o.fifo);

  // 2. The graph.
  ComponentRegistry reg;
  ValidateOptions vo;
  vo.plugin_path = {BENCH_PLUGIN_DIR};
  ValidationResult v = validateDeploymentText(deploymentXml(o), "/tmp/bench_realtime.xml", reg, vo);
  if (!v.ok()) {
    std::cerr << "bench_realtime: the deployment is invalid:\n" << v.diagnostics.format();
    return 1;
  }
  const std::size_t cap = static_cast<std::size_t>(o.seconds * 1000.0 * 1.05) + 2000;
  Observed ob;
  ob.state_arrival.assign(cap, 0);
  ob.cmd_arrival.assign(cap, 0);
  ob.status.assign(cap, 0);

  bench::RawDds raw(o.domain, "singularis_participant");
  fdds::DataReader* state_reader = raw.reader(raw.topic<msg::JointStatePubSubType>("joint_state"), "monitor");
  fdds::DataReader* cmd_reader = raw.reader(raw.topic<msg::JointTorqueCommandPubSubType>("torque"), "monitor");
  bench::WaitSetReader<msg::JointState> state_mon(state_reader, o.fifo, [&ob, cap](const msg::JointState& s, std::int64_t now) {
    const std::uint64_t k = s.stamp().cycle();
    ob.states.fetch_add(1, std::memory_order_relaxed);
    if (k >= cap) {
      ob.beyond.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ob.state_arrival[k] = now;
    ob.status[k] = s.status();
    if (k > ob.last_state.load(std::memory_order_relaxed)) ob.last_state.store(k, std::memory_order_relaxed);
  });
  bench::WaitSetReader<msg::JointTorqueCommand> cmd_mon(cmd_reader, o.fifo,
                                                        [&ob, cap](const msg::JointTorqueCommand& c, std::int64_t now) {
                                                          const std::uint64_t k = c.stamp().cycle();
                                                          ob.cmds.fetch_add(1, std::memory_order_relaxed);
                                                          if (k < cap && ob.cmd_arrival[k] == 0) ob.cmd_arrival[k] = now;
                                                        });

  std::printf("graph: ode_plant 1 kHz + kinematics, region_detector, trajectory, osc_controller (%s, law %s), realtime, "
              "%.0f s ...\n",
              o.scenario.c_str(), o.law.c_str(), o.seconds);
  std::fflush(stdout);
  Runtime rt(v.deployment, "main", reg);
  rt.start();
  const Runtime::WaitResult wr = rt.wait(o.seconds + 30.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the last samples reach the monitor
  state_mon.stop();
  cmd_mon.stop();
  rt.stop();
  const std::vector<ComponentReport> report = rt.report();
  std::printf("\nruntime report:\n%s", formatReport(report).c_str());
  if (wr != Runtime::WaitResult::kFinished)
    std::printf("WARNING: the run did not finish normally (%s)\n", wr == Runtime::WaitResult::kError ? "a component failed" : "timeout");

  // Monitor analysis over cycles [kWarmupCycles, last].
  const std::uint64_t last = std::min<std::uint64_t>(ob.last_state.load(), cap - 1);
  std::uint64_t counted = 0, lost = 0, repeated = 0, hold_timeout = 0, other = 0, cmd_missing = 0;
  std::vector<std::int64_t> jitter, interval, loop;
  jitter.reserve(last + 1);
  interval.reserve(last + 1);
  loop.reserve(last + 1);
  for (std::uint64_t k = kWarmupCycles; k <= last; ++k) {
    if (ob.state_arrival[k] == 0) {
      ++lost;
      continue;
    }
    ++counted;
    switch (ob.status[k]) {
      case msg::PLANT_OK: break;
      case msg::PLANT_REPEATED: ++repeated; break;
      case msg::PLANT_HOLD_TIMEOUT: ++hold_timeout; break;
      default: ++other; break;
    }
    if (ob.state_arrival[k - 1] != 0) {
      const std::int64_t d = ob.state_arrival[k] - ob.state_arrival[k - 1];
      interval.push_back(d);
      jitter.push_back(std::llabs(d - kPeriodNs));
    }
    if (k < last) {
      if (ob.cmd_arrival[k] == 0) ++cmd_missing;
      else loop.push_back(ob.cmd_arrival[k] - ob.state_arrival[k]);
    }
  }
  const bench::Summary sj = bench::summarize(jitter), si = bench::summarize(interval), sl = bench::summarize(loop);

  const ComponentReport* plant = nullptr;
  for (const ComponentReport& r : report)
    if (r.name == "plant") plant = &r;

  std::printf("\nrealtime 1 kHz, %.0f s graph run, %.0f s floor run; cycles %llu..%llu counted (%llu states)\n", o.seconds,
              floor_s, static_cast<unsigned long long>(kWarmupCycles), static_cast<unsigned long long>(last),
              static_cast<unsigned long long>(counted));
  std::printf("  commands at the plant: PLANT_REPEATED %llu (%.3f %%), PLANT_HOLD_TIMEOUT %llu, other non-OK %llu\n",
              static_cast<unsigned long long>(repeated), counted ? 100.0 * static_cast<double>(repeated) / static_cast<double>(counted) : 0.0,
              static_cast<unsigned long long>(hold_timeout), static_cast<unsigned long long>(other));
  std::printf("  at the monitor: states lost %llu, commands never seen %llu, states beyond the buffer %llu\n",
              static_cast<unsigned long long>(lost), static_cast<unsigned long long>(cmd_missing),
              static_cast<unsigned long long>(ob.beyond.load()));
  if (plant != nullptr)
    std::printf("  plant (runtime report): cycles %llu, missed cycles %llu, deadline misses %llu, update errors %llu\n",
                static_cast<unsigned long long>(plant->cycles), static_cast<unsigned long long>(plant->missed_cycles),
                static_cast<unsigned long long>(plant->deadline_misses), static_cast<unsigned long long>(plant->update_errors));
  std::uint64_t others_missed = 0;
  for (const ComponentReport& r : report)
    if (r.name != "plant") others_missed += r.missed_cycles;
  std::printf("  data-triggered components: missed cycles (sum) %llu\n\n", static_cast<unsigned long long>(others_missed));

  std::printf("  %-44s %10s %10s %10s\n", "", "p50", "p99", "max");
  printRow("floor: wake-up lateness", fl.lateness, 1e3, "us");
  if (plant != nullptr) {
    bench::Summary pj;
    pj.p50 = plant->jitter_median * 1e9;
    pj.p99 = plant->jitter_p99 * 1e9;
    pj.max = plant->jitter_max * 1e9;
    pj.n = plant->cycles;
    printRow("plant: wake-up lateness (runtime report)", pj, 1e3, "us");
    bench::Summary pe;
    pe.p50 = plant->exec_median * 1e9;
    pe.p99 = plant->exec_p99 * 1e9;
    pe.max = plant->exec_max * 1e9;
    pe.n = plant->cycles;
    printRow("plant: update() time (runtime report)", pe, 1e3, "us");
  }
  printRow("floor: period jitter |interval - 1 ms|", fl.jitter, 1e3, "us");
  printRow("state topic: period jitter at the monitor", sj, 1e3, "us");
  printRow("state topic: interval at the monitor", si, 1e3, "us");
  printRow("loop: command k arrival - state k arrival", sl, 1e3, "us");
  std::printf("\n  ratios to the floor (p50 / p99 / max):\n");
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  std::printf("    state-topic period jitter / floor period jitter: %.2f / %.2f / %.2f\n", ratio(sj.p50, fl.jitter.p50),
              ratio(sj.p99, fl.jitter.p99), ratio(sj.max, fl.jitter.max));
  if (plant != nullptr)
    std::printf("    plant wake-up lateness / floor wake-up lateness: %.2f / %.2f / %.2f\n",
                ratio(plant->jitter_median * 1e9, fl.lateness.p50), ratio(plant->jitter_p99 * 1e9, fl.lateness.p99),
                ratio(plant->jitter_max * 1e9, fl.lateness.max));
  return wr == Runtime::WaitResult::kError ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const char* e = std::getenv("BENCH_REALTIME_SECONDS")) o.seconds = std::atof(e);
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--seconds") o.seconds = std::stod(value());
      else if (a == "--floor-seconds") o.floor_seconds = std::stod(value());
      else if (a == "--scenario") o.scenario = value();
      else if (a == "--law") o.law = value();
      else if (a == "--domain") o.domain = std::stoi(value());
      else if (a == "--fifo") o.fifo = std::stoi(value());
      else if (a == "--executor") o.executor = value();
      else throw std::invalid_argument("unknown argument " + a);
    }
    if (!(o.seconds > 0)) throw std::invalid_argument("--seconds must be > 0");
  } catch (const std::exception& e) {
    std::cerr << "bench_realtime: " << e.what() << "\n"
              << "usage: bench_realtime [--seconds S] [--floor-seconds S] [--scenario NAME] [--law LAW] [--domain D] "
                 "[--fifo PRIO] [--executor shared|dedicated]\n";
    return 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "bench_realtime: " << e.what() << "\n";
    return 1;
  }
}
