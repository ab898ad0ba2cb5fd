// The controller-switch figures of a run, from the plant's side (its CommandAudit: per step, the
// applied command's source and torque, and the plant's counts of cycles with no command or two)
// and the deployment's switch replies. Shared by the `metrics` component (live) and
// `singularis analyze` (from a recording), so both give the same JSON.
//
// The JSON gains `cycles_without_command` and `cycles_with_two_commands` (the plant's totals;
// null without an audit) and `switches`: one object per step whose applied command came from
// another controller than the previous one: `from`, `to`, `effective_cycle` (that step),
// `requested_cycle` and `latency_s` (from the SwitchReply for it, null without one),
// `torque_jump_ratio` (‖Δτ‖∞ of the applied torque at that step over the median ‖Δτ‖∞ of the 100
// steps around it, 50 on each side), `max_torque_jump_ratio_after` (the largest such ratio over
// the 50 steps after it, where a take-over's offset fades out), `command_cycle` (the cycle stamped on
// the command applied at that step: the incoming controller's first command used; below
// `effective_cycle` when it reached the plant late) and `late_steps_at_switch` (how many
// of the two steps the jump spans, the switch step and the one before, applied a command stamped
// with an earlier cycle than their own: in realtime, a command that came late makes the plant keep
// the previous one, and the next step then carries two cycles' change; always 0 in lockstep).
#pragma once

#include "singularis/msg/CommandAudit.h"
#include "singularis/msg/ControllerSwitch.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace singularis::robot {

class SwitchFigures {
 public:
  // Storage for `cycles` steps of `dof` joints (allocates; call outside the control cycle).
  void configure(std::size_t cycles, int dof) {
    dof_ = static_cast<std::size_t>(dof);
    applied_.assign(cycles * dof_, 0.0);
    source_of_.assign(cycles, kNoSource);
    have_.assign(cycles, 0);
    command_cycle_.assign(cycles, 0);
    replies_.assign(kMaxReplies, Reply{});
    reset();
  }
  void reset() noexcept {
    std::fill(have_.begin(), have_.end(), 0);
    std::fill(command_cycle_.begin(), command_cycle_.end(), 0);
    std::fill(source_of_.begin(), source_of_.end(), kNoSource);
    sources_used_ = replies_used_ = replies_dropped_ = 0;
    audit_cycle_ = without_ = two_ = 0;
    have_totals_ = false;
  }

  // Real-time (no allocation): the plant's audit of step `a.stamp().cycle()`.
  void recordAudit(const msg::CommandAudit& a) noexcept {
    const std::size_t cycle = static_cast<std::size_t>(a.stamp().cycle());
    if (cycle >= have_.size()) return;
    have_[cycle] = 1;
    command_cycle_[cycle] = a.command_cycle();
    for (std::size_t i = 0; i < dof_; ++i) applied_[cycle * dof_ + i] = a.tau()[i];
    source_of_[cycle] = sourceIndex(a.source().c_str());
    if (!have_totals_ || cycle >= audit_cycle_) {
      audit_cycle_ = cycle;
      without_ = a.cycles_without_command();
      two_ = a.cycles_with_two_commands();
      have_totals_ = true;
    }
  }
  // Real-time (no allocation): one switch reply.
  void recordReply(const msg::SwitchReply& r) noexcept {
    if (r.activated().empty()) return;  // (a BEST_EFFORT reply may be partly done)
    if (replies_used_ >= replies_.size()) {
      ++replies_dropped_;
      return;
    }
    Reply& x = replies_[replies_used_++];
    copyName(x.to, r.activated()[0].c_str());
    x.requested = r.requested_cycle();
    x.effective = r.effective_cycle();
    x.latency = r.latency();
  }
  std::size_t repliesDropped() const noexcept { return replies_dropped_; }
  static constexpr std::size_t maxReplies() { return kMaxReplies; }

  // The method's JSON (metricsToJson) with the switch figures appended. `audited`: whether the
  // run had an audit at all (otherwise the counts are null).
  std::string appendTo(const std::string& json, bool audited) const {
    std::ostringstream o;
    o << ",\n  \"cycles_without_command\": " << (audited && have_totals_ ? std::to_string(without_) : "null");
    o << ",\n  \"cycles_with_two_commands\": " << (audited && have_totals_ ? std::to_string(two_) : "null");
    o << ",\n  \"switches\": [";
    std::uint8_t prev = kNoSource;
    bool first = true;
    std::vector<bool> reply_used(replies_used_, false);
    for (std::size_t k = 0; k < source_of_.size(); ++k) {
      const std::uint8_t src = source_of_[k];
      if (src == kNoSource) continue;
      if (prev != kNoSource && src != prev) {
        std::vector<double> around;
        for (std::size_t j = k >= 50 ? k - 50 : 0; j <= k + 50; ++j) {
          const double d = j == k ? -1.0 : jumpAt(j);
          if (d >= 0.0) around.push_back(d);
        }
        double ratio = std::nan(""), after = std::nan("");
        const double jump = jumpAt(k);
        if (!around.empty() && jump >= 0.0) {
          std::nth_element(around.begin(), around.begin() + static_cast<std::ptrdiff_t>(around.size() / 2), around.end());
          const double median = around[around.size() / 2];
          auto ratioOf = [median](double d) { return median > 0.0 ? d / median : (d == 0.0 ? 0.0 : std::nan("")); };
          ratio = ratioOf(jump);
          double worst = 0.0;
          for (std::size_t j = k + 1; j <= k + 50; ++j) worst = std::max(worst, std::max(0.0, jumpAt(j)));
          after = ratioOf(worst);
        }
        // The reply of this switch: the incoming controller's, effective at this step (or just
        // before it, when the plant applied the first command late).
        const Reply* reply = nullptr;
        for (std::size_t r = 0; r < replies_used_ && reply == nullptr; ++r)
          if (!reply_used[r] && std::strncmp(replies_[r].to, sources_[src], msg::NAME_LENGTH) == 0 &&
              replies_[r].effective <= k && replies_[r].effective + 3 >= k) {
            reply = &replies_[r];
            reply_used[r] = true;
          }
        o << (first ? "\n    " : ",\n    ") << "{\"from\": \"" << sources_[prev] << "\", \"to\": \"" << sources_[src]
          << "\", \"requested_cycle\": " << (reply ? std::to_string(reply->requested) : "null")
          << ", \"effective_cycle\": " << k << ", \"torque_jump_ratio\": " << number(ratio)
          << ", \"max_torque_jump_ratio_after\": " << number(after)
          << ", \"command_cycle\": " << command_cycle_[k]
          << ", \"late_steps_at_switch\": " << (lateAt(k) ? 1 : 0) + (lateAt(k - 1) ? 1 : 0)
          << ", \"latency_s\": " << (reply ? number(reply->latency) : "null") << "}";
        first = false;
      }
      prev = src;
    }
    o << (first ? "]" : "\n  ]") << "\n}";
    const std::size_t end = json.rfind('}');
    if (end == std::string::npos) return json;
    std::string head = json.substr(0, end);
    while (!head.empty() && (head.back() == '\n' || head.back() == ' ')) head.pop_back();
    return head + o.str();
  }

 private:
  static constexpr std::uint8_t kNoSource = 0xff;
  static constexpr std::size_t kMaxSources = 32;
  static constexpr std::size_t kMaxReplies = 8192;
  struct Reply {
    char to[msg::NAME_LENGTH + 1] = {};
    std::uint64_t requested = 0, effective = 0;
    double latency = 0.0;
  };

  // Copies a name of at most NAME_LENGTH characters into a NAME_LENGTH + 1 buffer, terminated.
  static void copyName(char (&to)[msg::NAME_LENGTH + 1], const char* from) noexcept {
    const std::size_t n = ::strnlen(from, msg::NAME_LENGTH);
    std::memcpy(to, from, n);
    to[n] = '\0';
  }

  std::uint8_t sourceIndex(const char* name) noexcept {
    if (name[0] == '\0') return kNoSource;
    for (std::size_t i = 0; i < sources_used_; ++i)
      if (std::strncmp(sources_[i], name, msg::NAME_LENGTH) == 0) return static_cast<std::uint8_t>(i);
    if (sources_used_ >= kMaxSources) return kNoSource;
    copyName(sources_[sources_used_], name);
    return static_cast<std::uint8_t>(sources_used_++);
  }

  // Step k applied a command stamped with an earlier cycle (it came late; realtime only).
  bool lateAt(std::size_t k) const { return have_[k] && command_cycle_[k] < k; }

  // ‖τ(k) − τ(k−1)‖∞ of the applied torque; < 0 when either step is missing.
  double jumpAt(std::size_t k) const {
    if (k == 0 || k >= have_.size() || !have_[k] || !have_[k - 1]) return -1.0;
    double m = 0.0;
    for (std::size_t i = 0; i < dof_; ++i) m = std::max(m, std::abs(applied_[k * dof_ + i] - applied_[(k - 1) * dof_ + i]));
    return m;
  }

  static std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
  }

  std::size_t dof_ = 0;
  std::vector<double> applied_;          // per cycle, dof torques the plant applied
  std::vector<std::uint8_t> source_of_;  // per cycle, index into sources_ (kNoSource: none)
  std::vector<unsigned char> have_;
  std::vector<std::uint64_t> command_cycle_;  // per cycle, the cycle stamped on the applied command
  char sources_[kMaxSources][msg::NAME_LENGTH + 1] = {};
  std::size_t sources_used_ = 0;
  std::vector<Reply> replies_;
  std::size_t replies_used_ = 0, replies_dropped_ = 0;
  std::uint64_t audit_cycle_ = 0, without_ = 0, two_ = 0;
  bool have_totals_ = false;
};

}  // namespace singularis::robot
