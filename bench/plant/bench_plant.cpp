// Speed of the ODE plant: time per step of the full PUMA at dt = 1 ms and its real-time factor
// (rtf = dt / time per step, reported as a rate counter), against two peers run in the same
// process: one classical RK4 step of the model's forward dynamics, and the bare ODE chain (the
// same bodies and hinges without the motor rows). The ratios are printed after the table.
#include <benchmark/benchmark.h>
#include <ode/ode.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "singularis/model/dynamics.hpp"
#include "singularis/plant/plant.hpp"

namespace {

using namespace singularis;

constexpr double kDt = 1e-3;

const Model& puma() {
  static const Model model = buildModelFromUrdfFile(defaultUrdfPath());
  return model;
}

VectorX home() {
  VectorX q(6);
  q << 0.1, 0.6, -1.4, 0.2, 0.7, -0.3;
  return q;
}

// rtf: simulated seconds per wall-clock second, i.e. dt / (time per step). benchmark's kIsRate
// divides by the measured time, which gives exactly that (it prints it with a "/s" suffix).
void setRtf(benchmark::State& state) {
  state.counters["rtf"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kDt, benchmark::Counter::kIsRate);
}

// The full plant (armature, friction, stops, effort limits), holding the arm against gravity: the
// hold computes g(q) from the model every step, as a gravity-compensating controller would.
// Argument 1: Coulomb active set on (the default); 0: a bounded LCP row for every joint.
void BM_PlantStepHold(benchmark::State& state) {
  PlantConfig c;
  c.dt = kDt;
  c.friction_active_set = state.range(0) != 0;
  Plant plant(puma(), c);
  plant.reset(home(), VectorX::Zero(6));
  for (auto _ : state) benchmark::DoNotOptimize(plant.stepHold());
  setRtf(state);
}
BENCHMARK(BM_PlantStepHold)->Arg(1)->Arg(0);

// The full plant moving: a torque that swings every joint, friction and stops on.
void BM_PlantStepMoving(benchmark::State& state) {
  PlantConfig c;
  c.dt = kDt;
  c.friction_active_set = state.range(0) != 0;
  Plant plant(puma(), c);
  plant.reset(home(), VectorX::Zero(6));
  VectorX tau(6);
  long k = 0;
  for (auto _ : state) {
    const double s = (k++ / 500) % 2 ? -1.0 : 1.0;  // reverse every 0.5 s
    tau << 30.0 * s, 60.0 * s, 20.0 * s, 2.0 * s, 2.0 * s, 1.0 * s;
    benchmark::DoNotOptimize(plant.step(tau));
  }
  setRtf(state);
}
BENCHMARK(BM_PlantStepMoving)->Arg(1)->Arg(0);

// The passive plant without friction and stops: only the hinges and the armature rows.
void BM_PlantStepPassive(benchmark::State& state) {
  PlantConfig c;
  c.dt = kDt;
  c.friction = false;
  c.limits = false;
  Plant plant(puma(), c);
  const VectorX zero = VectorX::Zero(6);
  long k = 0;
  for (auto _ : state) {
    if (k++ % 2000 == 0) plant.reset(home(), zero);  // keep the motion alive and bounded
    benchmark::DoNotOptimize(plant.step(zero));
  }
  setRtf(state);
}
BENCHMARK(BM_PlantStepPassive);

// Peer 1: one RK4 step of the model's forward dynamics (four evaluations of A, b, g and a solve).
void BM_PeerModelRk4Step(benchmark::State& state) {
  const Model& m = puma();
  Data d(m);
  VectorX q = home(), qd = VectorX::Zero(6), tau = VectorX::Zero(6);
  VectorX k1(6), k2(6), k3(6), k4(6), qt(6), vt(6), v2(6), v3(6), v4(6);
  const double h = kDt;
  long k = 0;
  for (auto _ : state) {
    if (k++ % 2000 == 0) q = home(), qd.setZero();
    forwardDynamics(m, d, q, qd, tau, k1);
    qt = q + 0.5 * h * qd;
    v2 = qd + 0.5 * h * k1;
    forwardDynamics(m, d, qt, v2, tau, k2);
    qt = q + 0.5 * h * v2;
    v3 = qd + 0.5 * h * k2;
    forwardDynamics(m, d, qt, v3, tau, k3);
    qt = q + h * v3;
    v4 = qd + h * k3;
    forwardDynamics(m, d, qt, v4, tau, k4);
    q += (h / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4);
    qd += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    benchmark::DoNotOptimize(q.data());
  }
  setRtf(state);
}
BENCHMARK(BM_PeerModelRk4Step);

// Peer 2: the bare ODE chain, the same six bodies and hinges with no motor rows, dWorldStep.
void BM_PeerOdeBareChain(benchmark::State& state) {
  const Model& m = puma();
  Data d(m);
  dInitODE2(0);
  dWorldID world = dWorldCreate();
  dWorldSetGravity(world, 0, 0, -9.81);
  forwardKinematics(m, d, VectorX::Zero(6));
  dBodyID parent = nullptr;
  for (int i = 0; i < 6; ++i) {
    const Body& b = m.bodies[i];
    dBodyID body = dBodyCreate(world);
    dMass mass;
    const Matrix3d& I = b.inertia_com;
    dMassSetParameters(&mass, b.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    dBodySetMass(body, &mass);
    const Vector3d c = d.X_WB[i] * b.com;
    dBodySetPosition(body, c.x(), c.y(), c.z());
    dMatrix3 R;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) R[4 * r + k] = d.X_WB[i].R(r, k);
      R[4 * r + 3] = 0;
    }
    dBodySetRotation(body, R);
    dJointID j = dJointCreateHinge(world, nullptr);
    dJointAttach(j, body, parent);
    const Vector3d a = d.X_WB[i].R * b.axis, o = d.X_WB[i].p;
    dJointSetHingeAnchor(j, o.x(), o.y(), o.z());
    dJointSetHingeAxis(j, a.x(), a.y(), a.z());
    parent = body;
  }
  for (auto _ : state) dWorldStep(world, kDt);
  dWorldDestroy(world);
  setRtf(state);
}
BENCHMARK(BM_PeerOdeBareChain);

// Prints the table as usual, then the plant's figures and its ratios to the peers, from the
// median when repetitions are asked for (--benchmark_repetitions=N), else from the single run.
// CPU time is the cost on one core; wall time also counts any preemption by other processes.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type != Run::RT_Iteration && !median) continue;
      Times& t = times_[r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args)];
      if (median || !t.median) t = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime(), median};
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto rk4 = times_.find("BM_PeerModelRk4Step"), bare = times_.find("BM_PeerOdeBareChain");
    for (const char* plant : {"BM_PlantStepHold/1", "BM_PlantStepHold/0", "BM_PlantStepMoving/1",
                              "BM_PlantStepMoving/0", "BM_PlantStepPassive"}) {
      const auto it = times_.find(plant);
      if (it == times_.end()) continue;
      const Times& t = it->second;
      std::printf("%-22s %6.2f us/step cpu (%6.2f wall): real-time factor %6.1f (wall %6.1f) at dt = 1 ms", plant,
                  t.cpu_ns * 1e-3, t.real_ns * 1e-3, kDt / (t.cpu_ns * 1e-9), kDt / (t.real_ns * 1e-9));
      if (rk4 != times_.end()) std::printf("; %.2fx an RK4 model step", t.cpu_ns / rk4->second.cpu_ns);
      if (bare != times_.end()) std::printf("; %.2fx the bare ODE chain", t.cpu_ns / bare->second.cpu_ns);
      std::printf("\n");
    }
  }

 private:
  struct Times {
    double real_ns = 0.0, cpu_ns = 0.0;  // per iteration, in the reporter's unit (ns)
    bool median = false;
  };
  std::map<std::string, Times> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
