// Model benchmark: the Singularis model library beside Orocos KDL, for the PUMA 560.
//
// Both sides compute the same quantities at the same poses in the same run:
//   FkJacobian  forward kinematics of the flange + its geometric Jacobian (base frame, rows [v; w])
//   MassMatrix  joint-space mass matrix A(q), rotor armature included
//   Rnea        inverse dynamics A q̈ + b + g (recursive Newton-Euler)
//   Lambda      operational-space inertia Λ = (J A⁻¹ Jᵀ)⁻¹ at the flange, from q (J and A included)
//   FullUpdate  everything one operational-space cycle needs: FK, J, J̇q̇, A, b, g, Λ,
//               J̄ = A⁻¹ Jᵀ Λ, N = I − J̄ J, μ = J̄ᵀ b − Λ J̇q̇, p = J̄ᵀ g
//
// Singularis reads the shipped URDF; the KDL chain is built directly from the reference sheet
// (shared/reference/puma560.md: Corke's standard DH, masses, centres of mass, inertias, armature
// G² Jm). Before timing anything, main() checks that both give the same numbers at every
// benchmark pose and at qn, and that KDL reproduces the toolbox's printed values at qn; it exits
// with status 1 if they differ. The check goes to stderr, so --benchmark_format=json on stdout
// stays parseable (bench/ratios.py reads it).
//
// Singularis' Data caches kinematics for the q it last saw, so every iteration of every benchmark
// (both libraries alike) moves to the next of kPoses poses. All solver objects and arrays are
// allocated before the timed loops. The Eigen algebra written here (Λ in BM_KDL_Lambda,
// everything after KDL's solvers in BM_KDL_FullUpdate) is fixed-size 6x6 — the fastest a KDL user
// could write for this arm — so the ratios are conservative. The Singularis benchmarks call the
// library's own functions (operationalSpaceInertia, updateOperationalSpace), algebra included.
//
// Typical use:
//   build/bin/bench_model --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//   build/bin/bench_model --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//       --benchmark_format=json | python3 bench/ratios.py   (one command line)

#include "singularis/model/dynamics.hpp"
#include "singularis/model/model.hpp"

#include <benchmark/benchmark.h>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jntarrayvel.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <random>
#include <string>

namespace {

constexpr int kDof = 6;
constexpr int kPoses = 8;  // a power of two: the pose index wraps with a mask
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using ConstMap6d = Eigen::Map<const Matrix6d>;

// ---------------------------------------------------------------------------------------------
// The reference sheet's table (shared/reference/puma560.md), one row per joint.
struct PumaRow {
  double d, a, alpha;                 // standard DH, m and rad
  double mass;                        // kg
  std::array<double, 3> com;          // m, in DH frame j
  std::array<double, 3> inertia_com;  // Ixx, Iyy, Izz about the COM, frame j axes, kg m²
  double rotor_inertia;               // Jm, kg m², motor side
  double gear_ratio;                  // G
  double lower_deg, upper_deg;        // joint limits
};

constexpr std::array<PumaRow, kDof> kPuma = {{
    {0.0, 0.0, kPi / 2, 0.0, {0.0, 0.0, 0.0}, {0.0, 0.35, 0.0}, 200e-6, -62.6111, -160, 160},
    {0.0, 0.4318, 0.0, 17.4, {-0.3638, 0.006, 0.2275}, {0.13, 0.524, 0.539}, 200e-6, 107.815, -45, 225},
    {0.15005, 0.0203, -kPi / 2, 4.8, {-0.0203, -0.0141, 0.070}, {0.066, 0.086, 0.0125}, 200e-6, -53.7063,
     -225, 45},
    {0.4318, 0.0, kPi / 2, 0.82, {0.0, 0.019, 0.0}, {1.8e-3, 1.3e-3, 1.8e-3}, 33e-6, 76.0364, -110, 170},
    {0.0, 0.0, -kPi / 2, 0.34, {0.0, 0.0, 0.0}, {0.3e-3, 0.4e-3, 0.3e-3}, 33e-6, 71.923, -100, 100},
    {0.0, 0.0, 0.0, 0.09, {0.0, 0.0, 0.032}, {0.15e-3, 0.15e-3, 0.04e-3}, 33e-6, 76.686, -266, 266},
}};

const Vector6d kQn = (Vector6d() << 0.0, kPi / 4, kPi, 0.0, kPi / 4, 0.0).finished();

// ---------------------------------------------------------------------------------------------
// Benchmark poses: seeded, within the joint limits, away from the three PUMA singularities
// (det J = a2 S5 (d4 C3 + a3 S3) (a2 C2 + a3 C23 − d4 S23), reference sheet).
struct Sample {
  Vector6d q, qd, qdd;
};

std::array<Sample, kPoses> makeSamples() {
  std::mt19937 rng(560);  // mt19937's output is fixed by the standard; the mapping below too
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
  };
  const double a2 = kPuma[1].a, a3 = kPuma[2].a, d4 = kPuma[3].d;
  std::array<Sample, kPoses> samples;
  for (Sample& s : samples) {
    for (;;) {
      for (int j = 0; j < kDof; ++j) {
        s.q[j] = uniform(kPuma[j].lower_deg * kDeg, kPuma[j].upper_deg * kDeg);
        s.qd[j] = uniform(-1.0, 1.0);
        s.qdd[j] = uniform(-1.0, 1.0);
      }
      const double wrist = std::sin(s.q[4]);
      const double elbow = d4 * std::cos(s.q[2]) + a3 * std::sin(s.q[2]);
      const double shoulder = a2 * std::cos(s.q[1]) + a3 * std::cos(s.q[1] + s.q[2]) - d4 * std::sin(s.q[1] + s.q[2]);
      if (std::abs(wrist) > 0.3 && std::abs(elbow) > 0.1 && std::abs(shoulder) > 0.1) break;
    }
  }
  return samples;
}

// ---------------------------------------------------------------------------------------------
// Λ = (J A⁻¹ Jᵀ)⁻¹ from KDL's J and A (mapped, not copied), in fixed-size 6x6 Eigen: KDL has no
// Λ function, so this is what its user writes. Singularis times its own operationalSpaceInertia.
struct LambdaAlgebra {
  void compute(const ConstMap6d& J, const ConstMap6d& A) {
    A_llt.compute(A);
    Ainv_Jt.noalias() = A_llt.solve(J.transpose());
    Lambda = (J * Ainv_Jt).inverse();
  }
  Eigen::LLT<Matrix6d> A_llt;
  Matrix6d Ainv_Jt, Lambda;
};

// ---------------------------------------------------------------------------------------------
// Singularis side.
struct SingularisSide {
  explicit SingularisSide(const std::array<Sample, kPoses>& samples)
      : model(singularis::buildModelFromUrdfFile(singularis::defaultUrdfPath())),
        data(model),
        flange(model.frameIndex("flange")) {
    if (model.dof() != kDof)
      throw singularis::ModelError(model.source + ": expected the 6-joint PUMA 560, got " + std::to_string(model.dof()) +
                                   " joints");
    for (int i = 0; i < kPoses; ++i) {
      q[i] = samples[i].q;
      qd[i] = samples[i].qd;
      qdd[i] = samples[i].qdd;
    }
    tau = singularis::VectorX::Zero(model.dof());
    J = singularis::Matrix6X::Zero(6, model.dof());
  }

  // Λ from q: the library's own function (J, A and Λ).
  void lambda(const singularis::VectorX& q_now) {
    singularis::operationalSpaceInertia(model, data, q_now, flange);
  }
  const Matrix6d& Lambda() const { return data.Lambda; }

  singularis::Model model;
  singularis::Data data;
  int flange;
  std::array<singularis::VectorX, kPoses> q, qd, qdd;
  singularis::VectorX tau;
  singularis::Matrix6X J;
  singularis::Pose X_WF;
};

// ---------------------------------------------------------------------------------------------
// KDL side: the chain from the reference sheet. Segment j = RotZ joint (with the rotor armature
// G² Jm as the joint's 1-D inertia, which ChainDynParam::JntToMass and ChainIdSolver_RNE add on
// the diagonal) followed by Frame::DH(a, alpha, d, 0) = Tz(d) Tx(a) Rx(alpha); its tip frame is
// standard-DH frame j, in which the sheet gives the centre of mass and the inertia about it
// (RigidBodyInertia(m, c, I_c) takes exactly those and shifts to the frame origin itself).
KDL::Chain makePumaChain() {
  KDL::Chain chain;
  for (int j = 0; j < kDof; ++j) {
    const PumaRow& r = kPuma[j];
    const double armature = r.gear_ratio * r.gear_ratio * r.rotor_inertia;
    const KDL::Joint joint("joint" + std::to_string(j + 1), KDL::Joint::RotZ, 1.0, 0.0, armature);
    const KDL::RigidBodyInertia inertia(
        r.mass, KDL::Vector(r.com[0], r.com[1], r.com[2]),
        KDL::RotationalInertia(r.inertia_com[0], r.inertia_com[1], r.inertia_com[2], 0.0, 0.0, 0.0));
    chain.addSegment(KDL::Segment("link" + std::to_string(j + 1), joint, KDL::Frame::DH(r.a, r.alpha, r.d, 0.0),
                                  inertia));
  }
  return chain;
}

struct KdlSide {
  explicit KdlSide(const std::array<Sample, kPoses>& samples)
      : chain(makePumaChain()),
        fk(chain),
        jac_solver(chain),
        jacdot_solver(chain),
        dyn(chain, KDL::Vector(0.0, 0.0, -9.81)),
        rne(chain, KDL::Vector(0.0, 0.0, -9.81)),
        f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero()),
        J(kDof),
        A(kDof),
        b(kDof),
        g(kDof),
        tau(kDof) {
    for (int i = 0; i < kPoses; ++i) {
      q[i] = toJntArray(samples[i].q);
      qd[i] = toJntArray(samples[i].qd);
      qdd[i] = toJntArray(samples[i].qdd);
      q_qd[i] = KDL::JntArrayVel(q[i], qd[i]);
    }
  }
  KdlSide(const KdlSide&) = delete;  // the solvers hold references to chain
  KdlSide& operator=(const KdlSide&) = delete;

  static KDL::JntArray toJntArray(const Vector6d& v) {
    KDL::JntArray a(kDof);
    a.data = v;
    return a;
  }

  // Λ from q: KDL's Jacobian and mass matrix, then LambdaAlgebra.
  void lambda(const KDL::JntArray& q_now) {
    jac_solver.JntToJac(q_now, J);
    dyn.JntToMass(q_now, A);
    algebra.compute(ConstMap6d(J.data.data()), ConstMap6d(A.data.data()));
  }
  const Matrix6d& Lambda() const { return algebra.Lambda; }

  // As a KDL user writes the operational-space update: KDL's solvers, then fixed-size Eigen.

  void fullUpdate(int i) {
    fk.JntToCart(q[i], X_WF);
    jac_solver.JntToJac(q[i], J);
    jacdot_solver.JntToJacDot(q_qd[i], Jdot_qd);
    dyn.JntToMass(q[i], A);
    dyn.JntToCoriolis(q[i], qd[i], b);
    dyn.JntToGravity(q[i], g);
    const ConstMap6d J6(J.data.data());
    algebra.compute(J6, ConstMap6d(A.data.data()));
    const Matrix6d& Lambda = algebra.Lambda;
    Jbar.noalias() = algebra.Ainv_Jt * Lambda;
    N.setIdentity();
    N.noalias() -= Jbar * J6;
    Vector6d jdqd;
    jdqd << Jdot_qd.vel.x(), Jdot_qd.vel.y(), Jdot_qd.vel.z(), Jdot_qd.rot.x(), Jdot_qd.rot.y(), Jdot_qd.rot.z();
    mu.noalias() = Jbar.transpose() * b.data;
    mu.noalias() -= Lambda * jdqd;
    p.noalias() = Jbar.transpose() * g.data;
  }

  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac_solver;
  KDL::ChainJntToJacDotSolver jacdot_solver;  // default: hybrid (base frame, point = flange)
  KDL::ChainDynParam dyn;
  KDL::ChainIdSolver_RNE rne;
  KDL::Wrenches f_ext;
  std::array<KDL::JntArray, kPoses> q, qd, qdd;
  std::array<KDL::JntArrayVel, kPoses> q_qd;
  KDL::Frame X_WF;
  KDL::Jacobian J;
  KDL::Twist Jdot_qd;
  KDL::JntSpaceInertiaMatrix A;
  KDL::JntArray b, g, tau;
  LambdaAlgebra algebra;
  Matrix6d Jbar, N;
  Vector6d mu, p;
};

// Both sides, built once (main() builds them before the cross-check, so a bad URDF is reported
// there and never inside a timed loop).
struct Sides {
  std::array<Sample, kPoses> samples = makeSamples();
  SingularisSide singularis{samples};
  KdlSide kdl{samples};
};

std::unique_ptr<Sides> g_sides;

Sides& sides() { return *g_sides; }

// Columns that --benchmark_counters_tabular=true shows for every benchmark alike.
void setCounters(benchmark::State& state) {
  state.counters["poses"] = kPoses;
  state.counters["calls_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// ---------------------------------------------------------------------------------------------
// Benchmarks. Every iteration moves to the next pose.

void BM_Singularis_FkJacobian(benchmark::State& state) {
  SingularisSide& s = sides().singularis;
  int i = 0;
  for (auto _ : state) {
    s.X_WF = singularis::framePose(s.model, s.data, s.q[i], s.flange);
    singularis::pointJacobian(s.model, s.data, s.q[i], s.flange, singularis::Vector3d::Zero(), s.J);
    benchmark::DoNotOptimize(s.X_WF);
    benchmark::DoNotOptimize(s.J.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_KDL_FkJacobian(benchmark::State& state) {
  KdlSide& k = sides().kdl;
  int i = 0;
  for (auto _ : state) {
    k.fk.JntToCart(k.q[i], k.X_WF);
    k.jac_solver.JntToJac(k.q[i], k.J);
    benchmark::DoNotOptimize(k.X_WF);
    benchmark::DoNotOptimize(k.J.data.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_Singularis_MassMatrix(benchmark::State& state) {
  SingularisSide& s = sides().singularis;
  int i = 0;
  for (auto _ : state) {
    singularis::massMatrix(s.model, s.data, s.q[i]);
    benchmark::DoNotOptimize(s.data.A.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_KDL_MassMatrix(benchmark::State& state) {
  KdlSide& k = sides().kdl;
  int i = 0;
  for (auto _ : state) {
    k.dyn.JntToMass(k.q[i], k.A);
    benchmark::DoNotOptimize(k.A.data.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_Singularis_Rnea(benchmark::State& state) {
  SingularisSide& s = sides().singularis;
  int i = 0;
  for (auto _ : state) {
    singularis::inverseDynamics(s.model, s.data, s.q[i], s.qd[i], s.qdd[i], s.tau);
    benchmark::DoNotOptimize(s.tau.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_KDL_Rnea(benchmark::State& state) {
  KdlSide& k = sides().kdl;
  int i = 0;
  for (auto _ : state) {
    k.rne.CartToJnt(k.q[i], k.qd[i], k.qdd[i], k.f_ext, k.tau);
    benchmark::DoNotOptimize(k.tau.data.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_Singularis_Lambda(benchmark::State& state) {
  SingularisSide& s = sides().singularis;
  int i = 0;
  for (auto _ : state) {
    s.lambda(s.q[i]);
    benchmark::DoNotOptimize(s.data.Lambda.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_KDL_Lambda(benchmark::State& state) {
  KdlSide& k = sides().kdl;
  int i = 0;
  for (auto _ : state) {
    k.lambda(k.q[i]);
    benchmark::DoNotOptimize(k.algebra.Lambda.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_Singularis_FullUpdate(benchmark::State& state) {
  SingularisSide& s = sides().singularis;
  int i = 0;
  for (auto _ : state) {
    const bool ok = singularis::updateOperationalSpace(s.model, s.data, s.q[i], s.qd[i], s.flange);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(s.data.mu.data());
    benchmark::DoNotOptimize(s.data.p.data());
    benchmark::DoNotOptimize(s.data.N.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

void BM_KDL_FullUpdate(benchmark::State& state) {
  KdlSide& k = sides().kdl;
  int i = 0;
  for (auto _ : state) {
    k.fullUpdate(i);
    benchmark::DoNotOptimize(k.mu.data());
    benchmark::DoNotOptimize(k.p.data());
    benchmark::DoNotOptimize(k.N.data());
    i = (i + 1) & (kPoses - 1);
  }
  setCounters(state);
}

BENCHMARK(BM_Singularis_FkJacobian);
BENCHMARK(BM_KDL_FkJacobian);
BENCHMARK(BM_Singularis_MassMatrix);
BENCHMARK(BM_KDL_MassMatrix);
BENCHMARK(BM_Singularis_Rnea);
BENCHMARK(BM_KDL_Rnea);
BENCHMARK(BM_Singularis_Lambda);
BENCHMARK(BM_KDL_Lambda);
BENCHMARK(BM_Singularis_FullUpdate);
BENCHMARK(BM_KDL_FullUpdate);

// ---------------------------------------------------------------------------------------------
// Cross-check: the two libraries at every benchmark pose and at qn, and KDL against the toolbox.

// Largest |a − b| and largest |b| of one quantity, over all poses checked.
struct Difference {
  const char* name;
  double max_abs_diff = 0.0;
  double max_abs_ref = 0.0;
  bool absolute = false;  // compared absolutely (a quantity that is zero in exact arithmetic)

  template <typename A, typename B>
  void add(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) {
      max_abs_diff = INFINITY;
      return;
    }
    max_abs_diff = std::max(max_abs_diff, (a - b).cwiseAbs().maxCoeff());
    max_abs_ref = std::max(max_abs_ref, b.cwiseAbs().maxCoeff());
  }
  double measure() const { return absolute ? max_abs_diff : max_abs_diff / std::max(max_abs_ref, 1e-300); }
};

Eigen::Matrix3d toEigen(const KDL::Rotation& R) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return m;
}

Vector6d toEigen(const KDL::Twist& t) {
  return (Vector6d() << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z()).finished();
}

// Returns true if every quantity agrees to kAbortTolerance.
bool crossCheck(Sides& sides) {
  constexpr double kExpected = 1e-8;
  constexpr double kAbortTolerance = 1e-6;
  SingularisSide& s = sides.singularis;
  KdlSide& k = sides.kdl;

  // ASCII names: the table is aligned with printf widths.
  Difference position{"flange position"}, rotation{"flange rotation"}, jacobian{"Jacobian J"},
      jdot_qd{"Jdot qd"}, mass{"mass matrix A"}, gravity{"gravity g"}, coriolis{"Coriolis b"},
      rnea{"inverse dynamics (RNEA)"}, lambda{"Lambda"}, jbar{"Jbar = A^-1 J^T Lambda"},
      mu{"mu = Jbar^T b - Lambda Jdot qd"}, p{"p = Jbar^T g"}, nullspace{"N = I - Jbar J (absolute)"};
  nullspace.absolute = true;

  std::array<Sample, kPoses + 1> poses;
  std::copy(sides.samples.begin(), sides.samples.end(), poses.begin());
  poses[kPoses] = {kQn, Vector6d::Ones(), Vector6d::Ones()};

  for (const Sample& pose : poses) {
    const singularis::VectorX q = pose.q, qd = pose.qd, qdd = pose.qdd;
    const KDL::JntArray kq = KdlSide::toJntArray(pose.q), kqd = KdlSide::toJntArray(pose.qd),
                        kqdd = KdlSide::toJntArray(pose.qdd);

    const singularis::Pose X_WF = singularis::framePose(s.model, s.data, q, s.flange);
    k.fk.JntToCart(kq, k.X_WF);
    position.add(X_WF.p, Eigen::Vector3d(k.X_WF.p.x(), k.X_WF.p.y(), k.X_WF.p.z()));
    rotation.add(X_WF.R, toEigen(k.X_WF.M));

    singularis::pointJacobian(s.model, s.data, q, s.flange, singularis::Vector3d::Zero(), s.J);
    k.jac_solver.JntToJac(kq, k.J);
    jacobian.add(s.J, k.J.data);

    const singularis::Vector6 s_jdqd = singularis::pointJdotQdot(s.model, s.data, q, qd, s.flange, singularis::Vector3d::Zero());
    k.jacdot_solver.JntToJacDot(KDL::JntArrayVel(kq, kqd), k.Jdot_qd);
    jdot_qd.add(s_jdqd, toEigen(k.Jdot_qd));

    singularis::massMatrix(s.model, s.data, q);
    k.dyn.JntToMass(kq, k.A);
    mass.add(s.data.A, k.A.data);

    singularis::nonlinearEffects(s.model, s.data, q, qd);
    k.dyn.JntToGravity(kq, k.g);
    k.dyn.JntToCoriolis(kq, kqd, k.b);
    gravity.add(s.data.g, k.g.data);
    coriolis.add(s.data.b, k.b.data);

    singularis::inverseDynamics(s.model, s.data, q, qd, qdd, s.tau);
    k.rne.CartToJnt(kq, kqd, kqdd, k.f_ext, k.tau);
    rnea.add(s.tau, k.tau.data);

    s.lambda(q);
    k.lambda(kq);
    lambda.add(s.Lambda(), k.Lambda());

    // The library's own full update against KDL's.
    singularis::updateOperationalSpace(s.model, s.data, q, qd, s.flange);
    k.q[0] = kq;
    k.qd[0] = kqd;
    k.q_qd[0] = KDL::JntArrayVel(kq, kqd);
    k.fullUpdate(0);
    lambda.add(s.data.Lambda, k.Lambda());
    jbar.add(s.data.Jbar, k.Jbar);
    mu.add(s.data.mu, k.mu);
    p.add(s.data.p, k.p);
    nullspace.add(s.data.N, k.N);
  }
  // Restore the benchmark poses (slot 0 was borrowed above).
  k.q[0] = KdlSide::toJntArray(sides.samples[0].q);
  k.qd[0] = KdlSide::toJntArray(sides.samples[0].qd);
  k.q_qd[0] = KDL::JntArrayVel(k.q[0], k.qd[0]);

  std::fprintf(stderr, "Cross-check, Singularis (URDF %s) vs KDL (chain from the reference sheet),\n"
                       "%d benchmark poses + qn; relative = max|diff| / max|KDL|, expected <= %.0e, abort above %.0e\n",
               s.model.source.c_str(), kPoses, kExpected, kAbortTolerance);
  std::fprintf(stderr, "  %-31s %12s %12s %12s\n", "quantity", "max |diff|", "max |KDL|", "relative");
  bool ok = true;
  for (const Difference* d : {&position, &rotation, &jacobian, &jdot_qd, &mass, &gravity, &coriolis, &rnea,
                              &lambda, &jbar, &mu, &p, &nullspace}) {
    const double m = d->measure();
    const bool bad = !(m <= kAbortTolerance);
    ok = ok && !bad;
    std::fprintf(stderr, "  %-31s %12.3e %12.3e %12.3e%s\n", d->name, d->max_abs_diff, d->max_abs_ref, m,
                 bad ? "  <-- DIFFERS" : (m > kExpected ? "  (above 1e-8)" : ""));
  }

  // KDL's chain against the toolbox's printed values at qn (4 decimals): checks the chain built
  // here, so that the comparison above is against an independent, correct model.
  const Vector6d g_qn = (Vector6d() << 0, 31.6399, 6.0351, 0, 0.0283, 0).finished();
  Matrix6d A_qn;
  A_qn << 3.6594, -0.4044, 0.1006, -0.0025, 0, 0,  //
      -0.4044, 4.4137, 0.3509, 0, 0.0024, 0,       //
      0.1006, 0.3509, 0.9378, 0, 0.0015, 0,        //
      -0.0025, 0, 0, 0.1925, 0, 0,                 //
      0, 0.0024, 0.0015, 0, 0.1713, 0,             //
      0, 0, 0, 0, 0, 0.1941;
  const Vector6d lambda_diag_qn = (Vector6d() << 17.2954, 12.1909, 13.3348, 0.1941, 0.1713, 0.5791).finished();
  const KDL::JntArray kqn = KdlSide::toJntArray(kQn);
  k.dyn.JntToGravity(kqn, k.g);
  k.dyn.JntToMass(kqn, k.A);
  k.lambda(kqn);
  const double toolbox_diff = std::max({(k.g.data - g_qn).cwiseAbs().maxCoeff(), (k.A.data - A_qn).cwiseAbs().maxCoeff(),
                                        (k.Lambda().diagonal() - lambda_diag_qn).cwiseAbs().maxCoeff(),
                                        std::abs(k.Lambda()(0, 1) + 2.7542), std::abs(k.Lambda()(0, 2) + 9.6233),
                                        std::abs(k.Lambda()(1, 5) + 0.9652)});
  const bool toolbox_ok = toolbox_diff <= 1e-4;
  std::fprintf(stderr, "  KDL vs toolbox values at qn (g, A, Lambda; printed to 4 decimals): max |diff| = %.2e%s\n",
               toolbox_diff, toolbox_ok ? "" : "  <-- DIFFERS (tolerance 1e-4)");
  ok = ok && toolbox_ok;

  if (!ok)
    std::fprintf(stderr, "bench_model: Singularis and KDL disagree (see above); not running the benchmarks\n");
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  try {
    g_sides = std::make_unique<Sides>();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_model: %s\n", e.what());
    return 2;
  }
  if (!crossCheck(*g_sides)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  g_sides.reset();
  return 0;
}
