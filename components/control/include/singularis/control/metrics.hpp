// Run metrics of a scenario: computed from a per-cycle record, the same way for the direct-call
// simulation, a DDS deployment and a recording.
#pragma once

#include "singularis/model/model.hpp"

#include <Eigen/Geometry>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace singularis {

inline constexpr int kMaxRecordedRegions = 4;

// One control cycle, as recorded.
struct CycleSample {
  double t = 0.0;                // s since the start of the run
  VectorX q, qd, tau;            // rad, rad/s, commanded torque N m
  Vector3d p = Vector3d::Zero(), p_d = Vector3d::Zero();  // actual and desired position of E, m
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity(), R_d = Eigen::Quaterniond::Identity();
  Vector3d v = Vector3d::Zero(); // linear velocity of E, m/s
  std::array<double, kMaxRecordedRegions> factor{};
  std::array<bool, kMaxRecordedRegions> inside{};
  // Events the run announces, whose torque steps are not noise (see TorqueSteps): the trajectory
  // re-planned in this cycle; the command came from another law than the cycle before's (a
  // controller switch).
  bool replanned = false;
  bool switched = false;
};

struct MetricsInput {
  std::string scenario, controller;
  double nominal_duration_s = 0.0;
  Vector3d goal_position = Vector3d::Zero();
  Eigen::Quaterniond goal_orientation = Eigen::Quaterniond::Identity();
  VectorX effort_limits;
  std::vector<std::string> region_names;  // one per recorded factor
  std::vector<CycleSample> samples;       // uniformly spaced
};

// One per-cycle torque step: Δτ_k = τ_k − τ_{k−1} between consecutive cycles, and where it was.
struct TorqueStep {
  // Where step k lies. An event (a region's entry or exit, a re-plan, a controller switch) at cycle
  // k0 owns the steps k0 .. k0 + kEventWindowCycles − 1 (the latest event wins); a step no event
  // owns is `inside` the first region active in both its cycles, else `outside`.
  enum class Where { Outside, Inside, Entry, Exit, Replan, Switch };
  double value = 0.0;    // ‖Δτ_k‖∞ (per joint: |Δτ_k,j|), N m
  double t = 0.0;        // time of cycle k, s
  int joint = 0;         // the joint (1-based) with the largest |Δτ_k,j|
  Where where = Where::Outside;
  std::string region;    // Inside, Entry, Exit: the region's name
  int cycles_after = 0;  // Entry, Exit, Replan, Switch: k − k0
};
const char* torqueStepWhereName(TorqueStep::Where w);  // "outside", "inside", "entry", ...

// Every torque step of a run (all cycles, inside the regions too).
struct TorqueSteps {
  TorqueStep worst;                   // the largest ‖Δτ‖∞ anywhere (zero when there is no step)
  std::vector<TorqueStep> per_joint;  // joint j's largest |Δτ_j| (entry j − 1)
  struct PerRegion {
    std::optional<TorqueStep> inside, entry, exit;  // none: the run had no such step
  };
  std::map<std::string, PerRegion> regions;  // by region name
  std::optional<TorqueStep> event;    // the largest in a re-plan's or a switch's window
  // The noise floor: the p99 (nearest rank) of ‖Δτ‖∞ over the quiet steps, those no event owns
  // and neither of whose cycles saturated (some |τ_j| above its effort limit), inside the regions
  // and outside them; none when no step is quiet.
  std::optional<double> floor;
  int quiet_steps = 0;
  std::optional<double> floor_inside, floor_outside;  // the same over the quiet steps inside some
                                                      // region / outside every region
  std::optional<double> worst_over_floor;  // worst.value / floor
  std::optional<bool> clean;               // worst.value <= kCleanStepMultiple × floor
};

struct Metrics {
  std::string scenario, controller;
  double nominal_duration_s = 0.0;
  std::optional<double> time_to_goal_s;        // error < 1 mm, < 0.5°, speed < 1 mm/s from then on
  double final_position_error_mm = 0.0;        // to the goal, at the end
  double max_position_error_mm = 0.0;          // to the desired trajectory
  double rms_position_error_mm = 0.0;
  double max_orientation_error_deg = 0.0;
  std::optional<double> rms_error_inside_mm;   // over the cycles inside any region
  double max_torque_jump = 0.0;                // max ‖Δτ‖∞ between consecutive cycles, N m (= torque_steps.worst)
  std::optional<double> max_torque_jump_at_exit;  // over the exit windows of every region (none: no exit)
  std::optional<double> torque_jump_noise_floor;  // = torque_steps.floor
  TorqueSteps torque_steps;
  std::map<std::string, int> boundary_crossings;  // factor -> number of boundary crossings
  double time_inside_s = 0.0;
  double jerk_integral = 0.0;                  // ∫‖d³p/dt³‖² dt after light filtering, m²/s⁵
  double peak_torque_ratio = 0.0;              // max |τ|/limit
  int saturated_cycles = 0;                    // cycles with some |τ| above its limit
  double peak_joint_speed = 0.0;               // rad/s
};

// Thresholds of time_to_goal_s.
inline constexpr double kGoalPositionTolerance = 1e-3;     // m
inline constexpr double kGoalOrientationToleranceDeg = 0.5;
inline constexpr double kGoalSpeedTolerance = 1e-3;        // m/s
// The steps an event owns: its own cycle and the 9 after it (max_torque_jump_at_exit looks at the
// exits' windows; the noise floor leaves every event's window out).
inline constexpr int kEventWindowCycles = 10;
// A step is clean when it is within this multiple of the run's noise floor.
inline constexpr double kCleanStepMultiple = 3.0;
// The noise floor's quantile.
inline constexpr double kNoiseFloorQuantile = 0.99;
// The jerk filter: a centred moving average of this many samples, applied twice; the integral runs
// over the samples where both passes had a full window (it leaves out 2 windows at each end).
inline constexpr int kJerkFilterWindow = 21;

Metrics computeMetrics(const MetricsInput& in);
// The torque steps alone (computeMetrics fills Metrics::torque_steps with it).
TorqueSteps computeTorqueSteps(const MetricsInput& in);

// One torque step as a JSON object: value, t, joint, where, region (null), cycles_after (null).
std::string torqueStepToJson(const TorqueStep& st);

// The metrics as one JSON object with the keys of `singularis sim --json` (JSON text).
std::string metricsToJson(const Metrics& m, int indent = 2);

}  // namespace singularis
