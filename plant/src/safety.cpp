#include "singularis/plant/safety.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace singularis {

const char* toString(SafetyCause c) {
  switch (c) {
    case SafetyCause::kNone:
      return "none";
    case SafetyCause::kSaturation:
      return "sustained saturation";
    case SafetyCause::kTorque:
      return "torque far beyond the effort limit";
    case SafetyCause::kTrackingError:
      return "runaway tracking error";
  }
  return "?";
}

namespace {

std::uint64_t stepsOf(double seconds, double dt) {
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(seconds / dt - 1e-9)));
}

}  // namespace

SafetyMonitor::SafetyMonitor(const SafetyConfig& config, const VectorX& effort, double dt)
    : config_(config), effort_(effort), dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("safety monitor: the step must be > 0");
  for (double v : {config.saturation_time, config.torque_ratio, config.torque_time, config.tracking_error,
                   config.tracking_time})
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("safety monitor: every limit must be > 0");
  if (!(config.share > 0.0 && config.share <= 1.0))
    throw std::invalid_argument("safety monitor: the share must be in (0, 1]");
  sat_window_ = stepsOf(config.saturation_time, dt);
  torque_window_ = stepsOf(config.torque_time, dt);
  error_steps_ = stepsOf(config.tracking_time, dt);
  // More than share x window steps: floor(share x window) + 1 at least.
  sat_trip_ = static_cast<std::uint64_t>(std::floor(config.share * static_cast<double>(sat_window_)));
  torque_trip_ = static_cast<std::uint64_t>(std::floor(config.share * static_cast<double>(torque_window_)));
  ring_.assign(static_cast<std::size_t>(std::max(sat_window_, torque_window_)), 0u);
}

void SafetyMonitor::reset() noexcept {
  std::fill(ring_.begin(), ring_.end(), 0u);
  step_ = 0;
  sat_count_.fill(0);
  torque_count_.fill(0);
  peak_abs_.fill(0.0);
  error_run_ = 0;
  peak_sat_ = peak_torque_ = longest_error_ = 0;
  finding_ = SafetyFinding{};
}

SafetyCause SafetyMonitor::observe(const VectorX& tau_cmd, double t, double tracking_error) noexcept {
  if (tripped()) return finding_.cause;
  const int n = static_cast<int>(std::min<Eigen::Index>(std::min<Eigen::Index>(tau_cmd.size(), effort_.size()), 16));
  bool finite = true;
  for (int i = 0; i < n; ++i) finite = finite && std::isfinite(tau_cmd[i]);
  // This step's entry (a non-finite command, or none: nothing beyond a limit).
  std::uint32_t entry = 0;
  if (finite)
    for (int i = 0; i < n; ++i) {
      const double e = effort_[i], a = std::abs(tau_cmd[i]);
      if (e > 0.0 && a > e) entry |= 1u << i;
      if (e > 0.0 && a > config_.torque_ratio * e) entry |= 1u << (16 + i);
      peak_abs_[static_cast<std::size_t>(i)] = std::max(peak_abs_[static_cast<std::size_t>(i)], a);
    }
  // The entries leaving each window (written sat_window_ and torque_window_ steps ago).
  const std::size_t size = ring_.size();
  const std::uint32_t old_sat = step_ >= sat_window_ ? ring_[static_cast<std::size_t>((step_ - sat_window_) % size)] : 0u;
  const std::uint32_t old_torque =
      step_ >= torque_window_ ? ring_[static_cast<std::size_t>((step_ - torque_window_) % size)] : 0u;
  ring_[static_cast<std::size_t>(step_ % size)] = entry;
  ++step_;
  for (int i = 0; i < n; ++i) {
    const std::size_t j = static_cast<std::size_t>(i);
    if ((entry >> i) & 1u) ++sat_count_[j];
    if ((old_sat >> i) & 1u) --sat_count_[j];
    if ((entry >> (16 + i)) & 1u) ++torque_count_[j];
    if ((old_torque >> (16 + i)) & 1u) --torque_count_[j];
    peak_sat_ = std::max(peak_sat_, sat_count_[j]);
    peak_torque_ = std::max(peak_torque_, torque_count_[j]);
    // (The torque check first: it is the more specific finding.)
    if (!tripped() && torque_count_[j] > torque_trip_)
      finding_ = {SafetyCause::kTorque, i, t, t, torque_count_[j], torque_window_, tau_cmd[i], peak_abs_[j], effort_[i]};
    else if (!tripped() && sat_count_[j] > sat_trip_)
      finding_ = {SafetyCause::kSaturation, i, t, t, sat_count_[j], sat_window_, tau_cmd[i], peak_abs_[j], effort_[i]};
  }
  if (std::isfinite(tracking_error)) {
    error_run_ = tracking_error > config_.tracking_error ? error_run_ + 1 : 0;
    longest_error_ = std::max(longest_error_, error_run_);
    if (!tripped() && error_run_ > error_steps_)
      finding_ = {SafetyCause::kTrackingError, -1, t, t - static_cast<double>(error_run_ - 1) * dt_, error_run_, 0,
                  tracking_error, 0.0, config_.tracking_error};
  }
  return finding_.cause;
}

void SafetyMonitor::describe(char* buf, std::size_t n) const noexcept {
  if (n == 0) return;
  const SafetyFinding& f = finding_;
  switch (f.cause) {
    case SafetyCause::kNone:
      buf[0] = '\0';
      return;
    case SafetyCause::kSaturation:
      std::snprintf(buf, n,
                    "safety monitor at t = %.3f s: joint %d saturated in %llu of the last %llu steps (%.3g s; its "
                    "effort limit %.1f N m, commanded up to %.1f N m): sustained saturation (limit: %.0f %% of "
                    "<safety saturation_time> %.3g s)",
                    f.t, f.joint + 1, static_cast<unsigned long long>(f.steps), static_cast<unsigned long long>(f.window),
                    static_cast<double>(f.window) * dt_, f.limit, f.peak, config_.share * 100.0, config_.saturation_time);
      return;
    case SafetyCause::kTorque:
      std::snprintf(buf, n,
                    "safety monitor at t = %.3f s: joint %d commanded more than %.3g times its effort limit of %.1f N m "
                    "(up to %.1f N m, %.1f times) in %llu of the last %llu steps (%.3g s): torque far beyond the effort "
                    "limit (limit: %.0f %% of <safety torque_time> %.3g s beyond <safety torque_ratio>)",
                    f.t, f.joint + 1, config_.torque_ratio, f.limit, f.peak, f.peak / f.limit,
                    static_cast<unsigned long long>(f.steps), static_cast<unsigned long long>(f.window),
                    static_cast<double>(f.window) * dt_, config_.share * 100.0, config_.torque_time);
      return;
    case SafetyCause::kTrackingError:
      std::snprintf(buf, n,
                    "safety monitor at t = %.3f s: the controlled point was %.1f mm from its reference, more than %.1f "
                    "mm since t = %.3f s: runaway tracking error (limit: <safety tracking_error> %.3g m for "
                    "tracking_time %.3g s)",
                    f.t, f.value * 1e3, f.limit * 1e3, f.since, config_.tracking_error, config_.tracking_time);
      return;
  }
}

std::string SafetyMonitor::describe() const {
  char buf[512];
  describe(buf, sizeof buf);
  return buf;
}

}  // namespace singularis
