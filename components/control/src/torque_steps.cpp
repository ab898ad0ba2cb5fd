// The per-cycle torque steps of a run and its noise floor (metrics.hpp, TorqueSteps; the
// definitions are in docs/method.md, "Torque steps and the noise floor").
#include "singularis/control/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace singularis {
namespace {

using Where = TorqueStep::Where;

struct Event {
  long k0 = 0;
  Where kind = Where::Entry;
  int region = -1;
};

// Nearest-rank quantile: the smallest value with at least a fraction p of the values at or below it.
std::optional<double> nearestRank(std::vector<double>& v, double p) {
  if (v.empty()) return std::nullopt;
  const auto rank = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())));
  const size_t i = std::min(v.size() - 1, rank == 0 ? 0 : rank - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

void keepLarger(std::optional<TorqueStep>& slot, const TorqueStep& s) {
  if (!slot || s.value > slot->value) slot = s;
}

}  // namespace

const char* torqueStepWhereName(TorqueStep::Where w) {
  switch (w) {
    case Where::Outside: return "outside";
    case Where::Inside: return "inside";
    case Where::Entry: return "entry";
    case Where::Exit: return "exit";
    case Where::Replan: return "replan";
    case Where::Switch: return "switch";
  }
  return "?";
}

TorqueSteps computeTorqueSteps(const MetricsInput& in) {
  TorqueSteps out;
  const auto& s = in.samples;
  const long N = static_cast<long>(s.size());
  const int R = std::min<int>(static_cast<int>(in.region_names.size()), kMaxRecordedRegions);
  const int n = N > 0 ? static_cast<int>(s.front().tau.size()) : 0;
  for (int r = 0; r < R; ++r) out.regions[in.region_names[r]];
  out.per_joint.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) out.per_joint[j].joint = j + 1;
  if (N < 2) return out;

  // The events, in cycle order, and for every step the latest event whose window holds it.
  std::vector<Event> events;
  for (long k = 1; k < N; ++k) {  // (at one cycle a region's event is pushed last: it names the steps)
    if (s[k].replanned) events.push_back({k, Where::Replan, -1});
    if (s[k].switched) events.push_back({k, Where::Switch, -1});
    for (int r = 0; r < R; ++r)
      if (s[k].inside[r] != s[k - 1].inside[r]) events.push_back({k, s[k].inside[r] ? Where::Entry : Where::Exit, r});
  }
  std::vector<int> owner(static_cast<size_t>(N), -1);
  for (size_t e = 0; e < events.size(); ++e)
    for (long k = events[e].k0; k < std::min(N, events[e].k0 + kEventWindowCycles); ++k) owner[k] = static_cast<int>(e);

  // A saturated cycle (some |τ_j| above its effort limit) is not quiet either.
  std::vector<char> saturated(static_cast<size_t>(N), 0);
  for (long k = 0; k < N; ++k)
    for (int j = 0; j < n && j < in.effort_limits.size(); ++j)
      if (in.effort_limits[j] > 0.0 && std::abs(s[k].tau[j]) > in.effort_limits[j]) saturated[k] = 1;

  std::vector<double> quiet, quiet_inside, quiet_outside;
  quiet.reserve(static_cast<size_t>(N));
  size_t first_open = 0;  // events before this one own no step from k on
  for (long k = 1; k < N; ++k) {
    TorqueStep st;
    st.t = s[k].t;
    for (int j = 0; j < n; ++j) {
      const double d = std::abs(s[k].tau[j] - s[k - 1].tau[j]);
      if (d > st.value || st.joint == 0) {
        st.value = d;
        st.joint = j + 1;
      }
    }
    int inside = -1;
    for (int r = 0; r < R && inside < 0; ++r)
      if (s[k].inside[r] && s[k - 1].inside[r]) inside = r;
    if (owner[k] >= 0) {
      const Event& e = events[owner[k]];
      st.where = e.kind;
      st.cycles_after = static_cast<int>(k - e.k0);
      if (e.region >= 0) st.region = in.region_names[e.region];
    } else if (inside >= 0) {
      st.where = Where::Inside;
      st.region = in.region_names[inside];
    }

    if (st.value > out.worst.value || k == 1) out.worst = st;
    for (int j = 0; j < n; ++j) {
      const double d = std::abs(s[k].tau[j] - s[k - 1].tau[j]);
      if (d > out.per_joint[j].value || k == 1) {
        TorqueStep pj = st;
        pj.value = d;
        pj.joint = j + 1;
        out.per_joint[j] = pj;
      }
    }
    // Per region: a step inside (both cycles, no event's) counts for every region it is inside;
    // a step in an entry or exit window counts for that region's entry or exit.
    if (owner[k] < 0) {
      for (int r = 0; r < R; ++r)
        if (s[k].inside[r] && s[k - 1].inside[r]) {
          TorqueStep ir = st;
          ir.region = in.region_names[r];
          keepLarger(out.regions[in.region_names[r]].inside, ir);
        }
      if (!saturated[k] && !saturated[k - 1]) {
        quiet.push_back(st.value);
        (inside >= 0 ? quiet_inside : quiet_outside).push_back(st.value);
      }
    }
    while (first_open < events.size() && events[first_open].k0 + kEventWindowCycles <= k) ++first_open;
    for (size_t ei = first_open; ei < events.size() && events[ei].k0 <= k; ++ei) {
      const Event& e = events[ei];
      if (k >= e.k0 + kEventWindowCycles) continue;
      TorqueStep es = st;
      es.where = e.kind;
      es.cycles_after = static_cast<int>(k - e.k0);
      if (e.region >= 0) {
        es.region = in.region_names[e.region];
        auto& pr = out.regions[es.region];
        keepLarger(e.kind == Where::Entry ? pr.entry : pr.exit, es);
      } else {
        es.region.clear();
        keepLarger(out.event, es);
      }
    }
  }
  out.quiet_steps = static_cast<int>(quiet.size());
  out.floor = nearestRank(quiet, kNoiseFloorQuantile);
  out.floor_inside = nearestRank(quiet_inside, kNoiseFloorQuantile);
  out.floor_outside = nearestRank(quiet_outside, kNoiseFloorQuantile);
  if (out.floor && *out.floor > 0.0) out.worst_over_floor = out.worst.value / *out.floor;
  if (out.floor) out.clean = out.worst.value <= kCleanStepMultiple * *out.floor;
  return out;
}

}  // namespace singularis
