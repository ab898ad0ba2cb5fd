#include "singularis/control/path_check.hpp"

#include "singularis/control/regions.hpp"
#include "singularis/model/dynamics.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace singularis {
namespace {

// Task error of the controlled point at q: [p − p(q); rotation vector of R R(q)ᵀ] (W frame).
Vector6 poseError(const Model& model, Data& data, int frame, const Vector3d& offset, const Vector3d& p,
                  const Eigen::Quaterniond& R, const VectorX& q) {
  const Pose X = framePose(model, data, q, frame);
  Vector6 e;
  e.head<3>() = p - X * offset;
  e.tail<3>() = quaternionLog(R.normalized() * Eigen::Quaterniond(X.R).conjugate());
  return e;
}

}  // namespace

std::pair<double, double> solvePose(const Model& model, int frame, const Vector3d& offset, const Vector3d& p,
                                    const Eigen::Quaterniond& R, VectorX& q, const PathCheckConfig& cfg,
                                    int iterations) {
  Data data(model);
  Matrix6X J;
  JacobianSvd svd;
  const int n = model.dof();
  Vector6 e = poseError(model, data, frame, offset, p, R, q);
  for (int it = 0; it < (iterations < 0 ? cfg.iterations : iterations); ++it) {
    if (e.head<3>().norm() < 1e-12 && e.tail<3>().norm() < 1e-12) break;
    pointJacobian(model, data, q, frame, offset, J);
    svd.compute(J);
    const double sigma = svd.values[std::min(5, n - 1)];
    const double lambda2 =
        sigma < cfg.dls_epsilon ? cfg.dls_lambda_max2 * (1.0 - (sigma / cfg.dls_epsilon) * (sigma / cfg.dls_epsilon)) : 0.0;
    const Matrix6 JJt = J * J.transpose() + lambda2 * Matrix6::Identity();
    const VectorX dq = J.transpose() * JJt.ldlt().solve(e);
    VectorX q_new = q + dq;
    const Vector6 e_new = poseError(model, data, frame, offset, p, R, q_new);
    if (e_new.norm() > e.norm()) {  // a step that makes it worse: halve it once, else stop
      q_new = q + 0.5 * dq;
      const Vector6 e_half = poseError(model, data, frame, offset, p, R, q_new);
      if (e_half.norm() > e.norm()) break;
      q = q_new;
      e = e_half;
      continue;
    }
    q = q_new;
    e = e_new;
  }
  return {e.head<3>().norm(), e.tail<3>().norm()};
}

PathMeasure measurePath(const Scenario& sc, const std::string& region, const PathCheckConfig& cfg,
                        const std::function<double(const Model&, const VectorX&)>& named) {
  const Model model = buildModelFromUrdfFile(sc.urdf);
  const int frame = model.frameIndex(sc.frame);
  const int n = model.dof();
  Data data(model);
  auto detector = makeSingularityModel(model, sc.regions);
  ModelState ms(n);
  RegionState rs;
  PathMeasure out;
  out.min_limit_margin = std::numeric_limits<double>::infinity();
  out.min_named = std::numeric_limits<double>::infinity();
  const VectorX zero = VectorX::Zero(n);

  // The desired path: the moves' rest-to-rest quintics from the start pose, as the generator plans them.
  std::vector<TaskTrajectory> trajs;
  {
    const Pose X0 = framePose(model, data, sc.q0, frame);
    Vector3d p_prev = X0 * sc.offset;
    Eigen::Quaterniond R_prev(X0.R);
    double t0 = 0.0;
    for (const Move& mv : sc.moves) {
      trajs.push_back(TaskTrajectory::fromRest(t0, mv.duration, p_prev, R_prev, mv.position, mv.orientation));
      t0 += mv.duration;
      p_prev = mv.position;
      R_prev = mv.orientation;
    }
  }
  const double T = sc.nominalDuration();
  const int K = std::max(2, cfg.samples);
  auto refAt = [&](double t) {
    for (const TaskTrajectory& tr : trajs)
      if (t <= tr.endTime()) return tr.at(t);
    return trajs.back().at(t);
  };
  auto timeOf = [&](int k) { return T * k / K; };

  // The factors of the detector's regions at q; ratio = |s| / s0.
  auto regionRatios = [&](const VectorX& q, std::vector<double>& ratio, std::vector<bool>* active) {
    computeModelState(model, data, q, zero, frame, sc.offset, ms);
    detector->update(ms, rs);
    ratio.resize(static_cast<size_t>(rs.count));
    if (active) active->resize(static_cast<size_t>(rs.count));
    for (int r = 0; r < rs.count; ++r) {
      const Region& g = rs.regions[r];
      ratio[r] = g.threshold > 0.0 ? std::abs(g.factor) / g.threshold : std::abs(g.factor);
      if (active) (*active)[r] = g.active;
    }
  };
  std::vector<double> ratio;
  std::vector<bool> active;
  detector->reset();
  regionRatios(sc.q0, ratio, &active);
  out.regions.resize(ratio.size());
  int focus = -1;
  for (size_t r = 0; r < ratio.size(); ++r) {
    out.regions[r].name = rs.regions[r].name;
    out.regions[r].min_ratio = std::numeric_limits<double>::infinity();
    out.regions[r].start_inside = active[r];
    if (out.regions[r].name == region) focus = static_cast<int>(r);
  }
  auto record = [&](double t, const VectorX& q, double ep, double eo) {
    for (int i = 0; i < n; ++i) {
      const double margin = std::min(q[i] - model.bodies[i].lower, model.bodies[i].upper - q[i]);
      if (margin < out.min_limit_margin) {
        out.min_limit_margin = margin;
        out.limit_joint = i + 1;
      }
    }
    regionRatios(q, ratio, nullptr);
    bool outside = true;
    for (size_t r = 0; r < ratio.size() && r < out.regions.size(); ++r) {
      outside = outside && ratio[r] > 1.0;
      if (ratio[r] < out.regions[r].min_ratio) {
        out.regions[r].min_ratio = ratio[r];
        out.regions[r].t_min = t;
      }
    }
    out.max_position_residual_all = std::max(out.max_position_residual_all, ep);
    if (outside) {
      out.max_position_residual = std::max(out.max_position_residual, ep);
      out.max_orientation_residual = std::max(out.max_orientation_residual, eo);
    }
    if (named) out.min_named = std::min(out.min_named, std::abs(named(model, q)));
  };
  auto track = [&](double t, VectorX& q) {
    const TaskReference ref = refAt(t);
    return solvePose(model, frame, sc.offset, ref.p, ref.R, q, cfg);
  };

  // Forward over the whole path once, to find the closest approach.
  std::vector<VectorX> forward(static_cast<size_t>(K + 1), sc.q0);
  int k_star = 0;
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= K; ++k) {
    if (k > 0) {
      forward[k] = forward[k - 1];
      const TaskReference ref = refAt(timeOf(k));
      solvePose(model, frame, sc.offset, ref.p, ref.R, forward[k], cfg);
    }
    regionRatios(forward[k], ratio, nullptr);
    double c = std::numeric_limits<double>::infinity();
    for (size_t r = 0; r < ratio.size(); ++r)
      if (focus < 0 || static_cast<int>(r) == focus) c = std::min(c, ratio[r]);
    if (c < closest) {
      closest = c;
      k_star = k;
    }
  }
  out.t_closest = timeOf(k_star);
  // The forward half up to the closest approach (residuals re-measured on the same configurations).
  for (int k = 0; k <= k_star; ++k) {
    std::pair<double, double> e{0.0, 0.0};
    if (k > 0) {
      VectorX q = forward[k - 1];
      e = track(timeOf(k), q);
    }
    record(timeOf(k), forward[k], e.first, e.second);
  }
  // The goal, solved from q0, and the backward half from it down to the closest approach.
  out.q_goal = sc.q0;
  {
    const Move& last = sc.moves.back();
    const auto [ep, eo] = solvePose(model, frame, sc.offset, last.position, last.orientation, out.q_goal, cfg, 2000);
    out.goal_position_residual = ep;
    out.goal_orientation_residual = eo;
  }
  VectorX q = out.q_goal;
  record(T, q, out.goal_position_residual, out.goal_orientation_residual);
  for (int k = K - 1; k >= k_star; --k) {
    const auto e = track(timeOf(k), q);
    record(timeOf(k), q, e.first, e.second);
  }
  return out;
}

}  // namespace singularis
