// The ODE plant: a simulation of the arm that follows the dynamics the controllers assume.
//
// Built from a singularis::Model (the same one the controllers use; the URDF is not read again),
// it simulates with ODE 0.16 in double precision: one ODE body per moving body, hinge joints on the
// model axes, gravity, and the motors: rotor armature, viscous and Coulomb friction, joint stops and
// effort limits. ODE types stay out of this header (the engine is a private detail of the library).
//
// Units SI (s, rad, rad/s, N m). q, qd and every torque are joint-side quantities in the joint
// order of Model::bodies; a positive torque accelerates the joint in its positive direction.
//
// How each part of the model is represented (docs/plant.md gives the derivations):
//
//  * Bodies. Body i is an ODE body whose origin is its centre of mass and whose axes are the body
//    frame's axes, so its mass is the model's mass, inertia_com as given (no rotation needed). The
//    world is created at q = 0, where ODE records each hinge's reference angle; reset() then places
//    every body at forwardKinematics(q0) and gives it the velocity of the joint rates qd0.
//  * Joints. Joint i is an ODE hinge between body i and body i-1 (joint 1: the static world) at the
//    joint origin, on the model axis. q is ODE's hinge angle unwrapped across +-pi (ODE's angle is
//    wrapped to (-pi, pi]; the PUMA's joints 2, 3 and 6 travel further), qd is ODE's hinge rate.
//  * Armature and viscous friction: one implicit joint-space row per joint. ODE has no armature, so
//    each hinge's own motor row (dParamFMax = infinity, so its force is unbounded) is made a soft
//    constraint qd' = c - CFM * lambda. dWorldStep solves, for the constraint forces lambda,
//      (J M^-1 J^T + CFM/h) lambda = c/h - J (v/h + M^-1 f_ext),   v' = v + h M^-1 (f_ext + J^T lambda)
//    i.e. J v' = c - CFM lambda: ODE scales both c and CFM by 1/h internally (ODE 0.16,
//    dxStepIsland_Stage2a/2b; verified: a body of inertia I on a hinge through its centre of mass,
//    principal axis on the hinge, under a unit torque accelerates at 1/(I + G^2 Jm) to 1e-15).
//    With Ia = G^2 Jm, Bv = G^2 B (viscous; 0 with friction off) and qd_k the rate at the start
//    of the step,
//      CFM = h / (Ia + h Bv),   c = dParamVel = Ia qd_k / (Ia + h Bv)
//    the row's torque is lambda = -Ia (qd_{k+1} - qd_k)/h - Bv qd_{k+1}: exactly the armature
//    term of the model's mass matrix and the viscous term, both backward Euler like ODE's own
//    step. A joint with Ia = Bv = 0 has no such row.
//  * Coulomb friction (friction on), set-valued, no chatter at rest. With Tc+ >= 0 >= Tc- the motor
//    side constants, Tc_s = |G| (Tc+ - Tc-)/2 and Tc_a = |G| (Tc+ + Tc-)/2, the joint receives the
//    constant torque -Tc_a plus the force of a row with target rate 0 bounded to [-Tc_s, Tc_s]
//    (an ODE AMotor on the hinge axis, CFM 1e-10). Sliding forward this totals -|G| Tc+, sliding
//    backward -|G| Tc-, as the model's frictionTorque; at rest the friction is any torque in
//    [-|G| Tc+, -|G| Tc-] that keeps the joint still (stiction up to the breakaway torque in each
//    direction; the row lets a stuck joint creep at CFM * force ~ 1e-9 rad/s), solved implicitly by
//    the LCP. Bounded rows are the expensive part of ODE's solver, so by default each joint's row is
//    guessed from the last step (sticking: merged into the joint's motor row; sliding: the bound
//    applied as a torque) and the guess verified against the LCP conditions after the step; a
//    failed guess is recomputed with the bounded row (PlantConfig::friction_active_set,
//    PlantCounters::friction_resolves). The LCP solution is unique, so both ways give it.
//  * Joint limits (limits on): a second AMotor axis with dParamLoStop/dParamHiStop at the model's
//    lower/upper limits, fed with the unwrapped q every step (the hinge's own stops would see the
//    wrapped angle). Stop ERP = 0.2, stop CFM = 1e-10, no bounce. A joint with infinite limits
//    (continuous) has none.
//  * Effort limits: the commanded torque saturates at +-Body::effort (effort 0: unlimited); each
//    saturated joint in a step is counted.
//  * Hold (a non-finite or wrongly sized command, a command timeout, or stepHold()):
//      tau_hold = g(q_k) - D qd_k,   D = PlantConfig::hold_damping (N m s/rad, every joint),
//    g from the model (zero with gravity off), saturated like any command. The constructor
//    refuses a D for which this explicit damping could be unstable (D h lambda_max(A(0)^-1) > 1).
//  * Stepping: dWorldStep with the fixed step h = PlantConfig::dt (semi-implicit Euler, finite
//    rotation mode). World ERP 0.2; the hinge rows are hard (world CFM 0). No collision geometry
//    (the arm does not collide with itself). Same inputs give bit-identical outputs.
//
// Real-time use: step(), stepNoCommand() and stepHold() do not allocate, throw or print after
// construction (ODE's step arena is reserved at construction; ODE's messages are counted, not
// printed). They return a StepCode; the constructor and reset() throw PlantError.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>

#include "singularis/model/dynamics.hpp"
#include "singularis/model/model.hpp"

namespace singularis {

// A model or configuration the plant cannot simulate, or an invalid reset state. The message names
// the link or joint at fault and what was expected.
class PlantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PlantConfig {
  double dt = 1e-3;               // fixed step h, s (> 0)
  bool friction = true;           // viscous and Coulomb joint friction
  bool limits = true;             // joint position stops
  bool gravity = true;            // Model::gravity_W on (off: no gravity, and g = 0 in the hold)
  double command_timeout = 0.05;  // s of simulated time after the last command before stepNoCommand() holds
  double hold_damping = 10.0;     // D of the hold torque g(q) - D qd, N m s/rad (>= 0)
  // Solve the Coulomb rows with a verified active-set guess (see the header comment); false: a
  // bounded LCP row for every joint every step. Same solution to round-off; true is faster.
  bool friction_active_set = true;
};

enum class StepCode : std::uint8_t {
  kOk = 0,         // the command was applied (possibly saturated)
  kRepeated,       // stepNoCommand() within the timeout: the last command was applied again
  kHoldNonFinite,  // the command had a NaN or an infinity: held instead
  kHoldBadSize,    // the command had the wrong number of joints: held instead
  kHoldTimeout,    // stepNoCommand() with no command within command_timeout: held
  kHoldRequested,  // stepHold()
  kFault,          // the simulation diverged (non-finite state); the plant no longer steps
};

const char* toString(StepCode code);

// The plant's outputs after the last step (or reset).
struct PlantOutput {
  VectorX q;            // joint angles, rad (unwrapped)
  VectorX qd;           // joint rates, rad/s
  VectorX tau_applied;  // motor torque applied during the last step, N m, joint side, after
                        // saturation (friction and armature excluded; they are the plant's own)
  double t = 0.0;       // simulated time, s (= step * dt)
  std::uint64_t step = 0;
  StepCode code = StepCode::kOk;
  int saturated = 0;  // joints saturated during the last step
};

// Counters since construction or the last reset().
struct PlantCounters {
  std::uint64_t steps = 0;
  std::uint64_t saturated_steps = 0;        // steps in which at least one joint saturated
  std::uint64_t saturated_joint_steps = 0;  // sum over steps of the joints saturated
  std::array<std::uint64_t, kMaxDof> saturated_per_joint{};
  std::uint64_t nonfinite_commands = 0;
  std::uint64_t bad_size_commands = 0;
  std::uint64_t timeout_hold_steps = 0;
  std::uint64_t requested_hold_steps = 0;
  std::uint64_t hold_steps = 0;         // all steps that applied the hold torque
  std::uint64_t friction_resolves = 0;  // steps recomputed after a failed Coulomb active-set guess
};

class Plant {
 public:
  // Builds the ODE world at q = qd = 0. Throws PlantError for a model it cannot simulate (no
  // <inertial> on a moving link, mass <= 0, an inertia that is not symmetric positive definite,
  // a non-finite or zero-length axis, ...) or an invalid configuration.
  explicit Plant(const Model& model, const PlantConfig& config = PlantConfig());
  ~Plant();
  // Every check the constructor makes, without ODE: what `singularis validate` runs for a
  // deployment's plant (the ode_plant component's checkParameters), so that validate refuses what
  // the plant would. Besides the above, each body within the physical ranges of
  // model/physical_limits.hpp (mass, radii of gyration, offsets, effort), so that nothing absurd
  // reaches ODE. Throws PlantError.
  static void check(const Model& model, const PlantConfig& config);
  // What reset() would refuse for this q0, qd0 (sizes, finite, within the limits); throws PlantError.
  static void checkState(const Model& model, const PlantConfig& config, const VectorX& q0, const VectorX& qd0);
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Sets q, qd (sizes dof, finite; within the limits when limits are on, else PlantError naming the
  // joint), t = 0, step = 0, clears the counters and forgets the last command.
  void reset(const VectorX& q0, const VectorX& qd0);

  // One step with a fresh command tau_cmd (N m, joint side). A command of the wrong size or with a
  // non-finite value is never applied: the plant holds and returns kHoldBadSize / kHoldNonFinite.
  StepCode step(const VectorX& tau_cmd);
  // One step without a fresh command: the last valid command again if it arrived no more than
  // command_timeout ago (simulated time), the hold otherwise (and before any command).
  StepCode stepNoCommand();
  // One step of the hold torque.
  StepCode stepHold();

  const PlantOutput& output() const { return out_; }
  const PlantCounters& counters() const { return counters_; }
  const Model& model() const { return model_; }
  const PlantConfig& config() const { return config_; }

  // The hold torque at the current state (unsaturated), written into tau; no allocation.
  void holdTorque(VectorX& tau);

  // ODE messages (warnings such as LCP trouble) seen by this process; ODE's printing is replaced
  // by this counter. ODE's error and debug handlers (an internal assertion, a fatal error) are
  // replaced too: by default they end the process (abort); here they throw, the step that met
  // one returns kFault and the plant never steps again (odeErrorCount() counts them).
  static std::uint64_t odeMessageCount();
  static std::uint64_t odeErrorCount();

 private:
  struct Ode;
  StepCode advance(StepCode code);
  void setState(const VectorX& q, const VectorX& qd);  // no checks; reset() checks

  Model model_;
  PlantConfig config_;
  Data data_;
  std::unique_ptr<Ode> ode_;
  PlantOutput out_;
  PlantCounters counters_;
  VectorX tau_motor_;  // motor torque of the step being taken
  VectorX last_cmd_;   // last valid command
  bool have_cmd_ = false;
  std::uint64_t last_cmd_step_ = 0;  // step index at which last_cmd_ arrived
  bool fault_ = false;
  bool ode_broken_ = false;  // ODE threw (an internal error): never stepped or reset again
  VectorX zero_;  // zero joint vector for the gravity pass
};

}  // namespace singularis
