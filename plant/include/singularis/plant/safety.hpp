// The plant's safety monitor: what an arm's drive electronics watch, independently of the
// controller that commands them (docs/plant.md, "Safety monitor").
//
// Per step it is given the torque the arm was commanded (before the effort limits saturate it)
// and, when the caller knows the reference, the position error of the controlled point. It trips
// on the first of:
//   * sustained saturation: one joint's command beyond its effort limit in more than
//     `share` of the steps of the last saturation_time (a sliding window: a controller that
//     bangs from one limit to the other saturates in runs of a hundred steps, never for long at
//     once, and is still caught);
//   * a torque far beyond the effort limit: one joint's command beyond torque_ratio times its
//     limit in more than `share` of the steps of the last torque_time;
//   * a runaway tracking error: the controlled point farther than tracking_error from its
//     reference for more than tracking_time without a break.
// A window counts from the first step: `share` x window steps are needed to trip. A step without a
// command (a missing one, the hold) counts as not saturated. A joint with no effort limit (0) is
// never saturated. A non-finite command is not judged here (the plant never applies one: it
// holds, Plant::step). What to do on a trip is the caller's: the deployed plant and
// `singularis plant` hold the arm and end the run with an error naming the finding;
// `singularis sim` reports it and changes nothing (the comparison runs every law to its end).
//
// Pure: no middleware, no ODE. observe() does not allocate, throw or print (real-time safe; the
// windows are allocated by the constructor); describe() writes into a caller's buffer.
#pragma once

#include "singularis/model/model.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace singularis {

struct SafetyConfig {
  double saturation_time = 1.0;  // s: the window of the saturation check
  double share = 0.5;            // of a window's steps, in (0, 1]
  double torque_ratio = 10.0;    // x the effort limit
  double torque_time = 0.2;      // s: the window of the torque check
  double tracking_error = 0.2;   // m
  double tracking_time = 0.05;   // s
};

enum class SafetyCause : std::uint8_t { kNone, kSaturation, kTorque, kTrackingError };
const char* toString(SafetyCause c);  // "none", "sustained saturation", "torque beyond the limit", "runaway tracking error"

struct SafetyFinding {
  SafetyCause cause = SafetyCause::kNone;
  int joint = -1;             // the joint (0-based) for saturation and torque
  double t = 0.0;             // when it tripped, s
  double since = 0.0;         // the tracking error: when it began, s
  std::uint64_t steps = 0;    // saturation and torque: the window's steps beyond the limit ...
  std::uint64_t window = 0;   // ... of this many
  double value = 0.0;         // the commanded torque (N m) or the error (m) at the trip
  double peak = 0.0;          // saturation and torque: the largest |command| in the window, N m
  double limit = 0.0;         // the effort limit (N m) or the error limit (m)
};

class SafetyMonitor {
 public:
  // `effort`: each joint's effort limit, N m (Model::effortLimits()); `dt`: the step, s. Throws
  // std::invalid_argument for a non-positive dt or limit.
  SafetyMonitor(const SafetyConfig& config, const VectorX& effort, double dt);

  void reset() noexcept;
  // One step at time t: the commanded torque, and the tracking error in m (NaN: not known this
  // step). Returns the cause once tripped (and kNone before); the first finding is kept.
  SafetyCause observe(const VectorX& tau_cmd, double t, double tracking_error) noexcept;

  bool tripped() const noexcept { return finding_.cause != SafetyCause::kNone; }
  const SafetyFinding& finding() const noexcept { return finding_; }
  const SafetyConfig& config() const noexcept { return config_; }
  // The finding in words, e.g. "safety monitor: joint 2 saturated for 0.501 s from t = 1.200 s
  // (commanded 512.3 N m, effort limit 186.4 N m; limit 0.5 s of sustained saturation)"; "" if
  // none. Writes at most n - 1 characters and a NUL; no allocation.
  void describe(char* buf, std::size_t n) const noexcept;
  std::string describe() const;
  // How close the run came to tripping (for reports): the largest share of a window's steps
  // saturated, and beyond torque_ratio, of any joint so far; the longest tracking-error excess, s.
  double peakSaturationShare() const noexcept { return static_cast<double>(peak_sat_) / static_cast<double>(sat_window_); }
  double peakTorqueShare() const noexcept { return static_cast<double>(peak_torque_) / static_cast<double>(torque_window_); }
  double longestTracking() const noexcept { return static_cast<double>(longest_error_) * dt_; }

 private:
  SafetyConfig config_;
  VectorX effort_;
  double dt_;
  std::uint64_t sat_window_, torque_window_, error_steps_;  // in steps
  std::uint64_t sat_trip_, torque_trip_;                    // steps in a window beyond which it trips
  // One entry per step observed: bit j = joint j saturated, bit 16 + j = joint j beyond the ratio.
  std::vector<std::uint32_t> ring_;
  std::uint64_t step_ = 0;
  std::array<std::uint64_t, kMaxDof> sat_count_{}, torque_count_{};  // per joint, in its window
  std::array<double, kMaxDof> peak_abs_{};  // the largest |command| since the last reset, per joint
  std::uint64_t error_run_ = 0;
  std::uint64_t peak_sat_ = 0, peak_torque_ = 0, longest_error_ = 0;
  SafetyFinding finding_;
};

}  // namespace singularis
