#include "singularis/plant/plant.hpp"

#include "singularis/model/physical_limits.hpp"

#include <ode/ode.h>

#include <Eigen/Eigenvalues>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <mutex>
#include <string>

namespace singularis {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWorldErp = 0.2;
// The hinge rows are hard: a serial chain's hinge rows are independent in every configuration, and
// ODE's default CFM (1e-10, i.e. 1e-7 on the diagonal at h = 1 ms) costs the single-hinge check a
// relative 4e-8. The Coulomb and stop rows, which share the inertial row's Jacobian, keep ODE's
// usual regularisation.
constexpr double kWorldCfm = 0.0;
constexpr double kRowCfm = 1e-10;
constexpr int kCoulombAxis = 0;  // AMotor axis numbers
constexpr int kLimitAxis = 1;

std::atomic<std::uint64_t> g_ode_messages{0};
std::atomic<std::uint64_t> g_ode_errors{0};

void countOdeMessage(int, const char*, va_list) { g_ode_messages.fetch_add(1, std::memory_order_relaxed); }

// What ODE's dError and dDebug become: they would call abort() (dDebug) or exit(1) (dError) after
// the handler returns, so the handler does not return. ODE is C++ built with unwind tables, so the
// exception passes through its frames; the world it leaves is never stepped again (fault_).
class OdeInternalError : public PlantError {
 public:
  using PlantError::PlantError;
};

[[noreturn]] void throwOdeError(int num, const char* msg, va_list ap) {
  g_ode_errors.fetch_add(1, std::memory_order_relaxed);
  char text[512];
  std::vsnprintf(text, sizeof text, msg ? msg : "", ap);
  throw OdeInternalError("ODE internal error " + std::to_string(num) + ": " + text);
}

// dInitODE2 and the handlers once per process, ODE's per-thread data once per thread that builds a
// plant (plants may be built and stepped on several threads at once, each its own), and the
// precision check.
void initOde() {
  static std::once_flag once;
  static bool double_precision = false;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&countOdeMessage);
    dSetErrorHandler(&throwOdeError);
    dSetDebugHandler(&throwOdeError);
    double_precision = dCheckConfiguration("ODE_double_precision") == 1;
  });
  thread_local bool thread_data = false;
  if (!thread_data) thread_data = dAllocateODEDataForThread(dAllocateMaskAll) != 0;
  if (!double_precision)
    throw PlantError(
        "ODE is not built in double precision (dCheckConfiguration(\"ODE_double_precision\") is 0); "
        "the plant needs libode built with dDOUBLE");
}

bool finite(const Vector3d& v) { return v.allFinite(); }

// Angle wrapped to [-pi, pi] (NaN for a non-finite angle).
inline double wrapPi(double a) { return std::remainder(a, 2.0 * kPi); }

inline int axisParam(int base, int axis) { return base + axis * dParamGroup; }

// How a joint's Coulomb friction enters one step. kBox is always exact (a bounded LCP row); the
// other modes are guesses that make the step cheaper and are verified after it.
enum class FrictionMode : std::uint8_t {
  kBox,       // row with force in [-Tc_s, Tc_s], target rate 0
  kStick,     // unbounded, merged into the joint's inertial row (verified: |force| <= Tc_s)
  kSlidePos,  // no row; the torque -Tc_s applied (verified: qd' >= CFM Tc_s)
  kSlideNeg,  // no row; the torque +Tc_s applied (verified: qd' <= -CFM Tc_s)
};

constexpr double kSlideMinRate = 1e-4;  // rad/s: slower joints are left to the bounded row

// Sets an AMotor axis's stops in an order that is valid whatever the previous ones were.
void setStops(dJointID motor, int axis, double lo, double hi) {
  dJointSetAMotorParam(motor, axisParam(dParamLoStop, axis), -dInfinity);
  dJointSetAMotorParam(motor, axisParam(dParamHiStop, axis), dInfinity);
  dJointSetAMotorParam(motor, axisParam(dParamHiStop, axis), hi);
  dJointSetAMotorParam(motor, axisParam(dParamLoStop, axis), lo);
}

}  // namespace

const char* toString(StepCode code) {
  switch (code) {
    case StepCode::kOk: return "ok";
    case StepCode::kRepeated: return "repeated";
    case StepCode::kHoldNonFinite: return "hold-nonfinite";
    case StepCode::kHoldBadSize: return "hold-bad-size";
    case StepCode::kHoldTimeout: return "hold-timeout";
    case StepCode::kHoldRequested: return "hold-requested";
    case StepCode::kFault: return "fault";
  }
  return "?";
}

std::uint64_t Plant::odeMessageCount() { return g_ode_messages.load(std::memory_order_relaxed); }
std::uint64_t Plant::odeErrorCount() { return g_ode_errors.load(std::memory_order_relaxed); }

struct Plant::Ode {
  dWorldID world = nullptr;
  // The world's own (self-threaded, i.e. sequential) threading implementation: ODE's default is one
  // object shared by every world of the process, which two worlds stepped on two threads at once
  // corrupt (an assertion in WaitWakeup); with one each, plants run in parallel threads.
  dThreadingImplementationID threading = nullptr;
  std::array<dBodyID, kMaxDof> body{};
  std::array<dJointID, kMaxDof> hinge{};
  std::array<dJointID, kMaxDof> motor{};  // AMotor per joint: Coulomb row (axis 0), stop rows (axis 1)
  // Per joint constants.
  std::array<double, kMaxDof> armature{};      // Ia = G^2 Jm
  std::array<double, kMaxDof> viscous{};       // Bv = G^2 B (0 with friction off)
  std::array<double, kMaxDof> coulomb_sym{};   // Tc_s
  std::array<double, kMaxDof> coulomb_bias{};  // Tc_a
  std::array<double, kMaxDof> vel_factor{};    // Ia / (Ia + h Bv)
  std::array<bool, kMaxDof> inertial_row{};    // Ia + Bv > 0
  std::array<double, kMaxDof> inertial_cfm{};  // h / (Ia + h Bv)
  std::array<double, kMaxDof> stick_cfm{};     // the inertial and a sticking row merged (see advance())
  std::array<double, kMaxDof> stick_vel_factor{};
  std::array<double, kMaxDof> effort{};          // +inf when unlimited
  std::array<double, kMaxDof> lower{}, upper{};  // stops (+-inf: none)
  std::array<double, kMaxDof> raw_angle{};       // ODE's wrapped hinge angle after the last step
  // Coulomb active set (see advance()): the mode of each joint's Coulomb row for the next step.
  std::array<FrictionMode, kMaxDof> mode{};
  std::array<dJointFeedback, kMaxDof> feedback{};  // the AMotor's torque on the child body
  std::array<bool, kMaxDof> has_coulomb{};         // friction on and Tc_s > 0
  std::array<bool, kMaxDof> limit_live{};          // the stop row may be live this step
  std::array<Vector3d, kMaxDof> axis_start{};      // hinge axis in W at the start of the step
  // Body states at the start of the step, to recompute a step whose active-set guess failed.
  std::array<std::array<double, 13>, kMaxDof> saved{};
  std::uint64_t timeout_steps = 0;

  ~Ode() {
    if (world) dWorldDestroy(world);  // destroys its bodies and joints
    if (threading) dThreadingFreeImplementation(threading);
  }
};

void Plant::check(const Model& model, const PlantConfig& config) {
  const int n = model.dof();
  const std::string src = model.source.empty() ? std::string("<model>") : model.source;
  auto fail = [&](const std::string& what) { throw PlantError(src + ": " + what); };
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };

  // Configuration.
  if (!(std::isfinite(config.dt) && config.dt > 0.0)) fail("plant dt must be a finite number > 0 s");
  if (!(std::isfinite(config.hold_damping) && config.hold_damping >= 0.0))
    fail("plant hold_damping must be a finite number >= 0 N m s/rad");
  if (!(config.command_timeout >= 0.0)) fail("plant command_timeout must be >= 0 s (infinity: never)");
  if (n < 1) fail("the model has no moving joint");
  if (!finite(model.gravity_W)) fail("model gravity is not finite");

  // The model, body by body: what ODE can simulate, within the physical ranges
  // (model/physical_limits.hpp) so that nothing absurd reaches it.
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    const std::string link = "link '" + b.link_name + "'";
    const std::string joint = "joint '" + b.joint_name + "'";
    if (!b.has_inertial)
      fail(link + " (moved by " + joint +
           ") has no <inertial>: the plant needs a mass and inertia for every moving link");
    if (!(std::isfinite(b.mass) && b.mass > 0.0))
      fail(link + ": mass must be a finite number > 0 kg, got " + std::to_string(b.mass));
    if (b.mass > physical::kMaxBodyMass)
      fail(link + ": a moving body of " + num(b.mass) + " kg (the link and what is fixed to it), expected at most " +
           num(physical::kMaxBodyMass) + " kg");
    if (!finite(b.com)) fail(link + ": centre of mass is not finite");
    if (b.com.cwiseAbs().maxCoeff() > physical::kMaxOffset)
      fail(link + ": centre of mass " + num(b.com.cwiseAbs().maxCoeff()) + " m from the joint, expected at most " +
           num(physical::kMaxOffset) + " m");
    const Matrix3d& I = b.inertia_com;
    if (!I.allFinite()) fail(link + ": inertia is not finite");
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + I.cwiseAbs().maxCoeff()))
      fail(link + ": inertia tensor is not symmetric");
    const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(I, Eigen::EigenvaluesOnly);
    if (!(eig.eigenvalues().minCoeff() > 0.0))
      fail(link + ": inertia about the centre of mass is not positive definite (smallest principal moment " +
           std::to_string(eig.eigenvalues().minCoeff()) + " kg m^2)");
    const double r_min = std::sqrt(eig.eigenvalues().minCoeff() / b.mass);
    const double r_max = std::sqrt(eig.eigenvalues().maxCoeff() / b.mass);
    if (r_min < physical::kMinGyrationRadius || r_max > physical::kMaxGyrationRadius)
      fail(link + ": radii of gyration " + num(r_min) + " to " + num(r_max) + " m, expected each in [" +
           num(physical::kMinGyrationRadius) + ", " + num(physical::kMaxGyrationRadius) + "] m");
    if (!(finite(b.axis) && std::abs(b.axis.norm() - 1.0) < 1e-9)) fail(joint + ": axis must be a finite unit vector");
    if (!(b.X_PJ.R.allFinite() && finite(b.X_PJ.p))) fail(joint + ": origin is not finite");
    if (b.X_PJ.p.cwiseAbs().maxCoeff() > physical::kMaxOffset)
      fail(joint + ": origin " + num(b.X_PJ.p.cwiseAbs().maxCoeff()) + " m from its parent, expected at most " +
           num(physical::kMaxOffset) + " m");
    if (std::isnan(b.lower) || std::isnan(b.upper) || b.lower > b.upper)
      fail(joint + ": limits must satisfy lower <= upper");
    if (!(std::isfinite(b.effort) && b.effort >= 0.0)) fail(joint + ": effort limit must be a finite number >= 0 N m");
    if (b.effort > physical::kMaxEffort)
      fail(joint + ": effort limit " + num(b.effort) + " N m, expected at most " + num(physical::kMaxEffort) + " N m");
    const Motor& m = b.motor;
    if (!(std::isfinite(m.gear_ratio) && std::isfinite(m.rotor_inertia) && m.rotor_inertia >= 0.0 &&
          std::isfinite(m.viscous) && m.viscous >= 0.0 && std::isfinite(m.coulomb_positive) &&
          m.coulomb_positive >= 0.0 && std::isfinite(m.coulomb_negative) && m.coulomb_negative <= 0.0))
      fail(joint + ": motor data must be finite with Jm >= 0, B >= 0, Tc+ >= 0 >= Tc-");
    if (std::abs(m.gear_ratio) > physical::kMaxGearRatio || m.rotor_inertia > physical::kMaxRotorInertia ||
        m.viscous > physical::kMaxMotorViscous || m.coulomb_positive > physical::kMaxMotorCoulomb ||
        -m.coulomb_negative > physical::kMaxMotorCoulomb)
      fail(joint + ": motor data outside the physical ranges (|G| <= " + num(physical::kMaxGearRatio) + ", Jm <= " +
           num(physical::kMaxRotorInertia) + " kg m^2, B <= " + num(physical::kMaxMotorViscous) + ", |Tc| <= " +
           num(physical::kMaxMotorCoulomb) + " N m)");
  }

  // The explicit damping of the hold must be stable: D h lambda_max(A^-1) <= 1 (at q = 0).
  Data data(model);
  const VectorX q0 = VectorX::Zero(n);
  massMatrix(model, data, q0);
  const Eigen::SelfAdjointEigenSolver<MatrixX> eig(data.A, Eigen::EigenvaluesOnly);
  const double lmin = eig.eigenvalues().minCoeff();
  if (!(lmin > 0.0)) fail("the mass matrix at q = 0 is not positive definite");
  if (config.hold_damping * config.dt / lmin > 1.0)
    fail("plant hold_damping " + std::to_string(config.hold_damping) + " N m s/rad is too large for dt " +
         std::to_string(config.dt) + " s (explicit damping needs D dt <= " + std::to_string(lmin) +
         " kg m^2, the smallest eigenvalue of A(0))");
}

void Plant::checkState(const Model& model, const PlantConfig& config, const VectorX& q0, const VectorX& qd0) {
  const int n = model.dof();
  if (q0.size() != n || qd0.size() != n)
    throw PlantError("plant reset: expected " + std::to_string(n) + " joint values in q0 and qd0, got " +
                     std::to_string(q0.size()) + " and " + std::to_string(qd0.size()));
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    if (!std::isfinite(q0[i]) || !std::isfinite(qd0[i]))
      throw PlantError("plant reset: joint '" + b.joint_name + "': q0 and qd0 must be finite");
    if (config.limits && (q0[i] < b.lower || q0[i] > b.upper))
      throw PlantError("plant reset: joint '" + b.joint_name + "': q0 = " + std::to_string(q0[i]) +
                       " rad is outside its limits [" + std::to_string(b.lower) + ", " + std::to_string(b.upper) + "]");
  }
}

Plant::Plant(const Model& model, const PlantConfig& config)
    : model_(model), config_(config), data_(model_), ode_(std::make_unique<Ode>()) {
  initOde();
  check(model_, config_);
  const int n = model_.dof();
  const std::string src = model_.source.empty() ? std::string("<model>") : model_.source;
  auto fail = [&](const std::string& what) { throw PlantError(src + ": " + what); };

  const double h = config_.dt;
  Ode& o = *ode_;
  if (std::isinf(config_.command_timeout))
    o.timeout_steps = std::numeric_limits<std::uint64_t>::max();
  else
    o.timeout_steps = static_cast<std::uint64_t>(std::floor(config_.command_timeout / h + 1e-9));

  o.world = dWorldCreate();
  if (!o.world) fail("ODE could not create a world");
  o.threading = dThreadingAllocateSelfThreadedImplementation();
  if (!o.threading) fail("ODE could not create a threading implementation");
  dWorldSetStepThreadingImplementation(o.world, dThreadingImplementationGetFunctions(o.threading), o.threading);
  const Vector3d g = config_.gravity ? model_.gravity_W : Vector3d::Zero();
  dWorldSetGravity(o.world, g.x(), g.y(), g.z());
  dWorldSetERP(o.world, kWorldErp);
  dWorldSetCFM(o.world, kWorldCfm);
  dWorldSetAutoDisableFlag(o.world, 0);
  // Keep ODE's step arena between steps, reserved generously so that no step reallocates it.
  dWorldStepReserveInfo reserve;
  reserve.struct_size = sizeof(reserve);
  reserve.reserve_factor = 2.0f;
  reserve.reserve_minimum = 1u << 20;
  dWorldSetStepMemoryReservationPolicy(o.world, &reserve);

  // Bodies and joints at q = 0 (ODE takes each hinge's zero angle from the pose at creation).
  forwardKinematics(model_, data_, VectorX::Zero(n));
  for (int i = 0; i < n; ++i) {
    const Body& b = model_.bodies[i];
    const Pose& X_WB = data_.X_WB[i];
    dBodyID body = dBodyCreate(o.world);
    o.body[i] = body;
    dMass mass;
    const Matrix3d& I = b.inertia_com;
    dMassSetParameters(&mass, b.mass, 0.0, 0.0, 0.0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    if (!dMassCheck(&mass)) fail("link '" + b.link_name + "': ODE refuses its mass properties");
    dBodySetMass(body, &mass);
    const Vector3d p_WC = X_WB * b.com;
    dBodySetPosition(body, p_WC.x(), p_WC.y(), p_WC.z());
    dMatrix3 R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R[4 * r + c] = X_WB.R(r, c);
      R[4 * r + 3] = 0.0;
    }
    dBodySetRotation(body, R);
    dBodySetGyroscopicMode(body, 1);
    dBodySetFiniteRotationMode(body, 1);  // rotate by exactly h |w| each step
    dBodySetFiniteRotationAxis(body, 0.0, 0.0, 0.0);

    const dBodyID parent = i == 0 ? nullptr : o.body[i - 1];
    const Vector3d a_W = X_WB.R * b.axis;
    const Vector3d& o_W = X_WB.p;
    dJointID hinge = dJointCreateHinge(o.world, nullptr);
    dJointAttach(hinge, body, parent);
    dJointSetHingeAnchor(hinge, o_W.x(), o_W.y(), o_W.z());
    dJointSetHingeAxis(hinge, a_W.x(), a_W.y(), a_W.z());
    o.hinge[i] = hinge;

    // The joint's Coulomb and stop rows: an AMotor whose two axes are the hinge axis, fixed in the
    // child body (rel = 1).
    dJointID motor = dJointCreateAMotor(o.world, nullptr);
    dJointAttach(motor, body, parent);
    dJointSetAMotorMode(motor, dAMotorUser);
    dJointSetAMotorNumAxes(motor, 2);
    for (int ax = 0; ax < 2; ++ax) dJointSetAMotorAxis(motor, ax, 1, a_W.x(), a_W.y(), a_W.z());
    o.motor[i] = motor;

    const Motor& m = b.motor;
    const double G = std::abs(m.gear_ratio);
    o.armature[i] = m.armature();
    o.viscous[i] = config_.friction ? G * G * m.viscous : 0.0;
    o.coulomb_sym[i] = config_.friction ? G * 0.5 * (m.coulomb_positive - m.coulomb_negative) : 0.0;
    o.coulomb_bias[i] = config_.friction ? G * 0.5 * (m.coulomb_positive + m.coulomb_negative) : 0.0;
    o.effort[i] = b.effort > 0.0 ? b.effort : std::numeric_limits<double>::infinity();

    // Armature and viscous friction: the hinge's motor row, lambda = (c - qd')/CFM with
    // CFM = h/(Ia + h Bv) and c = Ia qd_k/(Ia + h Bv) set every step (see the header).
    const double inertial = o.armature[i] + h * o.viscous[i];
    o.inertial_row[i] = inertial > 0.0;
    if (o.inertial_row[i]) {
      o.vel_factor[i] = o.armature[i] / inertial;
      o.inertial_cfm[i] = h / inertial;
      o.stick_cfm[i] = 1.0 / (1.0 / o.inertial_cfm[i] + 1.0 / kRowCfm);
      o.stick_vel_factor[i] = o.stick_cfm[i] / o.inertial_cfm[i] * o.vel_factor[i];
      dJointSetHingeParam(hinge, dParamCFM, o.inertial_cfm[i]);
      dJointSetHingeParam(hinge, dParamVel, 0.0);
      dJointSetHingeParam(hinge, dParamFMax, dInfinity);
    } else {
      o.stick_cfm[i] = kRowCfm;
      o.stick_vel_factor[i] = 0.0;
      dJointSetHingeParam(hinge, dParamFMax, 0.0);
    }
    // Coulomb friction: target rate 0, force bounded by Tc_s.
    dJointSetAMotorParam(motor, axisParam(dParamVel, kCoulombAxis), 0.0);
    dJointSetAMotorParam(motor, axisParam(dParamCFM, kCoulombAxis), kRowCfm);
    dJointSetAMotorParam(motor, axisParam(dParamFMax, kCoulombAxis), o.coulomb_sym[i]);
    o.has_coulomb[i] = o.coulomb_sym[i] > 0.0;
    dJointSetFeedback(motor, &o.feedback[i]);
    dJointSetAMotorParam(motor, axisParam(dParamFMax, kLimitAxis), 0.0);
    dJointSetAMotorParam(motor, axisParam(dParamStopERP, kLimitAxis), kWorldErp);
    dJointSetAMotorParam(motor, axisParam(dParamStopCFM, kLimitAxis), kRowCfm);
    dJointSetAMotorParam(motor, axisParam(dParamBounce, kLimitAxis), 0.0);
    o.lower[i] = config_.limits ? b.lower : -dInfinity;
    o.upper[i] = config_.limits ? b.upper : dInfinity;
    setStops(motor, kLimitAxis, o.lower[i], o.upper[i]);
  }

  tau_motor_ = VectorX::Zero(n);
  last_cmd_ = VectorX::Zero(n);
  zero_ = VectorX::Zero(n);
  out_.q = VectorX::Zero(n);
  out_.qd = VectorX::Zero(n);
  out_.tau_applied = VectorX::Zero(n);

  // One step at rest with every row live (armature, Coulomb, a locked stop) grows ODE's step arena
  // here rather than in the loop.
  setState(zero_, zero_);
  for (int i = 0; i < n; ++i) {
    dJointSetAMotorParam(o.motor[i], axisParam(dParamFMax, kCoulombAxis), 1.0);
    setStops(o.motor[i], kLimitAxis, 0.0, 0.0);
  }
  dWorldStep(o.world, h);
  for (int i = 0; i < n; ++i) {
    dJointSetAMotorParam(o.motor[i], axisParam(dParamFMax, kCoulombAxis), o.coulomb_sym[i]);
    setStops(o.motor[i], kLimitAxis, o.lower[i], o.upper[i]);
  }
  setState(zero_, zero_);
}

Plant::~Plant() = default;

void Plant::reset(const VectorX& q0, const VectorX& qd0) {
  if (ode_broken_) throw PlantError("plant reset: ODE met an internal error in an earlier step; make a new plant");
  checkState(model_, config_, q0, qd0);
  setState(q0, qd0);
}

void Plant::setState(const VectorX& q0, const VectorX& qd0) {
  const int n = model_.dof();
  Ode& o = *ode_;
  forwardKinematics(model_, data_, q0);
  Vector3d w_W = Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Body& b = model_.bodies[i];
    const Pose& X_WB = data_.X_WB[i];
    const Vector3d p_WC = X_WB * b.com;
    // Velocity of the COM: the sum over the joints j <= i of a_j x (p_C - o_j) qd_j.
    w_W += X_WB.R * b.axis * qd0[i];
    Vector3d v_WC = Vector3d::Zero();
    for (int j = 0; j <= i; ++j) {
      const Pose& X_WJ = data_.X_WB[j];
      v_WC += (X_WJ.R * model_.bodies[j].axis).cross(p_WC - X_WJ.p) * qd0[j];
    }
    dBodyID body = o.body[i];
    dBodySetPosition(body, p_WC.x(), p_WC.y(), p_WC.z());
    dMatrix3 R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R[4 * r + c] = X_WB.R(r, c);
      R[4 * r + 3] = 0.0;
    }
    dBodySetRotation(body, R);
    dBodySetLinearVel(body, v_WC.x(), v_WC.y(), v_WC.z());
    dBodySetAngularVel(body, w_W.x(), w_W.y(), w_W.z());
    dBodySetForce(body, 0.0, 0.0, 0.0);
    dBodySetTorque(body, 0.0, 0.0, 0.0);
  }
  for (int i = 0; i < n; ++i) {
    o.raw_angle[i] = dJointGetHingeAngle(o.hinge[i]);
    o.mode[i] = FrictionMode::kBox;
  }
  out_.q = q0;
  out_.qd = qd0;
  out_.tau_applied.setZero();
  out_.t = 0.0;
  out_.step = 0;
  out_.code = StepCode::kOk;
  out_.saturated = 0;
  counters_ = PlantCounters();
  have_cmd_ = false;
  last_cmd_.setZero();
  fault_ = false;
}

void Plant::holdTorque(VectorX& tau) {
  if (config_.gravity)
    inverseDynamics(model_, data_, out_.q, zero_, zero_, tau, true);
  else
    tau.setZero();
  tau.noalias() -= config_.hold_damping * out_.qd;
}

StepCode Plant::step(const VectorX& tau_cmd) {
  if (fault_) return StepCode::kFault;
  if (tau_cmd.size() != model_.dof()) {
    ++counters_.bad_size_commands;
    return advance(StepCode::kHoldBadSize);
  }
  if (!tau_cmd.allFinite()) {
    ++counters_.nonfinite_commands;
    return advance(StepCode::kHoldNonFinite);
  }
  last_cmd_ = tau_cmd;
  have_cmd_ = true;
  last_cmd_step_ = out_.step;
  return advance(StepCode::kOk);
}

StepCode Plant::stepNoCommand() {
  if (fault_) return StepCode::kFault;
  if (have_cmd_ && out_.step - last_cmd_step_ <= ode_->timeout_steps) return advance(StepCode::kRepeated);
  return advance(StepCode::kHoldTimeout);
}

StepCode Plant::stepHold() {
  if (fault_) return StepCode::kFault;
  return advance(StepCode::kHoldRequested);
}

StepCode Plant::advance(StepCode code) {
  const int n = model_.dof();
  const double h = config_.dt;
  Ode& o = *ode_;

  const bool hold = code != StepCode::kOk && code != StepCode::kRepeated;
  if (hold) {
    holdTorque(tau_motor_);
    ++counters_.hold_steps;
    if (code == StepCode::kHoldTimeout) ++counters_.timeout_hold_steps;
    if (code == StepCode::kHoldRequested) ++counters_.requested_hold_steps;
  } else {
    tau_motor_ = last_cmd_;
  }

  int saturated = 0;
  for (int i = 0; i < n; ++i) {
    const double lim = o.effort[i];
    double& tau = tau_motor_[i];
    if (!std::isfinite(tau)) tau = 0.0;  // unreachable for a finite state; nothing non-finite reaches ODE
    if (tau > lim) {
      tau = lim;
    } else if (tau < -lim) {
      tau = -lim;
    } else {
      continue;
    }
    ++saturated;
    ++counters_.saturated_per_joint[i];
  }
  if (saturated > 0) ++counters_.saturated_steps;
  counters_.saturated_joint_steps += static_cast<std::uint64_t>(saturated);

  // Coulomb active set. The exact law is a bounded LCP row per joint (kBox), but bounded rows are
  // the expensive part of ODE's Dantzig solver. Each joint's row is therefore guessed from the last
  // step: sticking (an unbounded row) or sliding (no row, the bound applied as a torque). After the
  // step the guess is checked against the LCP's own conditions for that row: a sticking force
  // within [-Tc_s, Tc_s], a sliding joint still moving the same way. The LCP matrix is positive
  // definite, so its solution is unique and a guess that passes gives that solution (to round-off).
  // A guess that fails turns the joint's row back into a bounded row and the step is recomputed
  // from the saved state; each retry adds a bounded row, so at most n retries happen.
  const bool active_set = config_.friction && config_.friction_active_set;
  if (active_set) {
    for (int i = 0; i < n; ++i) {
      auto& st = o.saved[i];
      const dReal* p = dBodyGetPosition(o.body[i]);
      const dReal* qu = dBodyGetQuaternion(o.body[i]);
      const dReal* v = dBodyGetLinearVel(o.body[i]);
      const dReal* w = dBodyGetAngularVel(o.body[i]);
      for (int k = 0; k < 3; ++k) st[k] = p[k], st[7 + k] = v[k], st[10 + k] = w[k];
      for (int k = 0; k < 4; ++k) st[3 + k] = qu[k];
    }
  } else {
    for (int i = 0; i < n; ++i) o.mode[i] = FrictionMode::kBox;
  }
  for (int attempt = 0;; ++attempt) {
    for (int i = 0; i < n; ++i) {
      dJointSetAMotorAngle(o.motor[i], kLimitAxis, out_.q[i]);
      o.limit_live[i] = !(o.lower[i] < out_.q[i] && out_.q[i] < o.upper[i]);
      double tau = tau_motor_[i] - o.coulomb_bias[i];
      double row_cfm = o.inertial_cfm[i], row_vel = o.vel_factor[i] * out_.qd[i];
      bool row = o.inertial_row[i];
      if (o.has_coulomb[i]) {
        double fmax = 0.0;
        switch (o.mode[i]) {
          case FrictionMode::kBox: fmax = o.coulomb_sym[i]; break;
          case FrictionMode::kStick:
            // Two unbounded rows on one Jacobian, qd' = c_a - CFM_a l_a = -CFM_s l_s, act as one row
            // qd' = c - CFM l (l = l_a + l_s) with 1/CFM = 1/CFM_a + 1/CFM_s, c = CFM c_a / CFM_a,
            // and the sticking force is l_s = -qd'/CFM_s: checked after the step.
            row = true;
            row_cfm = o.stick_cfm[i];
            row_vel = o.stick_vel_factor[i] * out_.qd[i];
            break;
          case FrictionMode::kSlidePos: tau -= o.coulomb_sym[i]; break;
          case FrictionMode::kSlideNeg: tau += o.coulomb_sym[i]; break;
        }
        dJointSetAMotorParam(o.motor[i], axisParam(dParamFMax, kCoulombAxis), fmax);
      }
      if (row) {
        dJointSetHingeParam(o.hinge[i], dParamFMax, dInfinity);
        dJointSetHingeParam(o.hinge[i], dParamCFM, row_cfm);
        dJointSetHingeParam(o.hinge[i], dParamVel, row_vel);
      } else {
        dJointSetHingeParam(o.hinge[i], dParamFMax, 0.0);
      }
      dJointAddHingeTorque(o.hinge[i], tau);
      if (active_set && attempt == 0) {
        dVector3 a;
        dJointGetHingeAxis(o.hinge[i], a);
        o.axis_start[i] = Vector3d(a[0], a[1], a[2]);
      }
    }

    try {
      dWorldStep(o.world, h);
    } catch (const OdeInternalError&) {  // the world is left as ODE left it, never stepped again
      ode_broken_ = true;
      fault_ = true;
      out_.code = StepCode::kFault;
      return StepCode::kFault;
    }
    if (!active_set) break;

    bool verified = true;
    for (int i = 0; i < n; ++i) {
      if (!o.has_coulomb[i]) continue;
      // The row's own rate J v' (the axis at the start of the step), which the LCP conditions are
      // about; ODE's hinge rate uses the axis at the end and differs by ~1e-9 rad/s.
      const dReal* w1 = dBodyGetAngularVel(o.body[i]);
      Vector3d w_rel(w1[0], w1[1], w1[2]);
      if (i > 0) {
        const dReal* w2 = dBodyGetAngularVel(o.body[i - 1]);
        w_rel -= Vector3d(w2[0], w2[1], w2[2]);
      }
      const double qd = o.axis_start[i].dot(w_rel);
      const double band = kRowCfm * o.coulomb_sym[i];
      bool ok = true;
      switch (o.mode[i]) {
        case FrictionMode::kBox: break;
        case FrictionMode::kStick: ok = std::abs(qd) <= band; break;  // |l_s| = |qd'| / CFM_s <= Tc_s
        case FrictionMode::kSlidePos: ok = qd >= band; break;
        case FrictionMode::kSlideNeg: ok = qd <= -band; break;
      }
      if (!ok) {
        o.mode[i] = FrictionMode::kBox;
        verified = false;
      }
    }
    if (verified) break;
    ++counters_.friction_resolves;
    for (int i = 0; i < n; ++i) {
      const auto& st = o.saved[i];
      dBodySetPosition(o.body[i], st[0], st[1], st[2]);
      const dQuaternion qu = {st[3], st[4], st[5], st[6]};
      dBodySetQuaternion(o.body[i], qu);
      dBodySetLinearVel(o.body[i], st[7], st[8], st[9]);
      dBodySetAngularVel(o.body[i], st[10], st[11], st[12]);
    }
  }

  bool ok = true;
  for (int i = 0; i < n; ++i) {
    const double raw = dJointGetHingeAngle(o.hinge[i]);
    const double qd = dJointGetHingeAngleRate(o.hinge[i]);
    out_.q[i] += wrapPi(raw - o.raw_angle[i]);
    o.raw_angle[i] = raw;
    out_.qd[i] = qd;
    ok = ok && std::isfinite(raw) && std::isfinite(qd) && std::isfinite(out_.q[i]);
  }
  if (active_set) {
    // The guess for the next step, from this step's outcome.
    for (int i = 0; i < n; ++i) {
      if (!o.has_coulomb[i]) continue;
      const double q = out_.q[i], qd = out_.qd[i];
      const bool limit_next = !(o.lower[i] < q && q < o.upper[i]);
      FrictionMode next = FrictionMode::kBox;
      bool at_bound = false;
      switch (o.mode[i]) {
        case FrictionMode::kStick: next = FrictionMode::kStick; break;  // verified
        case FrictionMode::kSlidePos:
        case FrictionMode::kSlideNeg: at_bound = true; break;
        case FrictionMode::kBox:
          if (!o.limit_live[i]) {  // the AMotor's torque is then the Coulomb row's alone
            const dReal* t = o.feedback[i].t1;
            const double bound = o.coulomb_sym[i] * (1.0 - 1e-9);
            at_bound = t[0] * t[0] + t[1] * t[1] + t[2] * t[2] >= bound * bound;
            if (!at_bound) next = FrictionMode::kStick;
          }
          break;
      }
      if (at_bound) {
        if (qd >= kSlideMinRate)
          next = FrictionMode::kSlidePos;
        else if (qd <= -kSlideMinRate)
          next = FrictionMode::kSlideNeg;
      }
      if (limit_next) next = FrictionMode::kBox;
      o.mode[i] = next;
    }
  }
  out_.tau_applied = tau_motor_;
  ++out_.step;
  out_.t = static_cast<double>(out_.step) * h;
  out_.saturated = saturated;
  ++counters_.steps;
  if (!ok) {
    fault_ = true;
    code = StepCode::kFault;
  }
  out_.code = code;
  return code;
}

}  // namespace singularis
