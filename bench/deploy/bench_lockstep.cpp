// Lockstep throughput: simulated seconds per wall second of the wrist crossing (6.5 s simulated,
// the paper's controller), three ways in the same run:
//   DirectLoop   singularis sim's loop (runSimulation: library calls, no middleware), the peer;
//   OneProcess   deploy/wrist-crossing.xml through the framework runtime (DDS, six components);
//   Split        deploy/wrist-crossing-split.xml: this process runs `plant`, two child processes
//                (`singularis deploy --process estimation|control`) the rest, data-sharing between them.
// The timed part of a deployment is from the first cycle (start() returned: everything matched,
// the start barrier passed) to the plant's last step; the start-up is reported as a counter.
// Counters: sim_x_realtime (simulated s per wall s) and, for the deployments, ratio_to_direct
// (fraction of the direct loop's speed measured in the same run). Goals (issue 5): one process
// >= 20x real time and >= 30 % of the direct loop; split >= 5x real time.
//
//   build/bin/bench_lockstep --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include "singularis/control/scenario.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/sim/simulation.hpp"

#include <benchmark/benchmark.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

namespace {
using namespace singularis;
using namespace singularis::framework;
using Clock = std::chrono::steady_clock;

const std::string kData = SINGULARIS_BENCH_DATA_DIR;
const std::string kExe = SINGULARIS_BENCH_EXE;
double g_direct_rate = 0.0;  // sim s per wall s of the last DirectLoop repetition
int g_domain = 150;

double simulatedSeconds() {
  const Scenario sc = loadScenario("wrist-crossing");
  return std::round(sc.runDuration() / sc.dt) * sc.dt;
}

void DirectLoop(benchmark::State& state) {
  const Scenario sc = loadScenario("wrist-crossing");
  const double sim_s = simulatedSeconds();
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const SimResult r = runSimulation(sc, "paper");
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    benchmark::DoNotOptimize(r.metrics.rms_position_error_mm);
    state.SetIterationTime(wall);
    g_direct_rate = sim_s / wall;
    state.counters["sim_x_realtime"] = g_direct_rate;
  }
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kExe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

void runDeployment(benchmark::State& state, const std::string& file, const std::vector<std::string>& others,
                   const std::string& here) {
  const double sim_s = simulatedSeconds();
  for (auto _ : state) {
    const int domain = g_domain++;
    ComponentRegistry registry;
    ValidationResult v = validateDeployment(kData + "/deploy/" + file, registry);
    if (!v.ok()) {
      state.SkipWithError(v.diagnostics.format().c_str());
      return;
    }
    std::vector<pid_t> children;
    for (const std::string& p : others)
      children.push_back(spawn({"singularis", "deploy", kData + "/deploy/" + file, "--process", p, "--domain",
                                std::to_string(domain), "--quiet"}));
    RuntimeOptions ro;
    ro.domain = domain;
    const auto t_start = Clock::now();
    Runtime rt(v.deployment, here, registry, ro);
    rt.start();
    const auto t0 = Clock::now();
    const Runtime::WaitResult r = rt.wait(120.0);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double startup = std::chrono::duration<double>(t0 - t_start).count();
    rt.stop();
    for (pid_t c : children) {
      int st = 0;
      waitpid(c, &st, 0);
    }
    if (r != Runtime::WaitResult::kFinished) {
      state.SkipWithError(("the deployment did not finish: " + rt.waitReason()).c_str());
      return;
    }
    state.SetIterationTime(wall);
    state.counters["sim_x_realtime"] = sim_s / wall;
    state.counters["startup_s"] = startup;
    if (g_direct_rate > 0.0) state.counters["ratio_to_direct"] = (sim_s / wall) / g_direct_rate;
  }
}

void OneProcess(benchmark::State& state) { runDeployment(state, "wrist-crossing.xml", {}, "main"); }
void Split(benchmark::State& state) {
  runDeployment(state, "wrist-crossing-split.xml", {"estimation", "control"}, "plant");
}

// Interleaved so that each deployment's ratio uses a direct-loop time from the same moment.
BENCHMARK(DirectLoop)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(OneProcess)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(DirectLoop)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(Split)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
