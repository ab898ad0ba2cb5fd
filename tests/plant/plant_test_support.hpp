// Shared helpers of the plant tests: the shipped PUMA, seeded states, and the independent truth
// (the model's forward dynamics integrated with classical RK4).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <random>
#include <vector>

#include "singularis/model/dynamics.hpp"
#include "singularis/model/model.hpp"

namespace singularis::test {

inline const Model& puma() {
  static const Model model = buildModelFromUrdfFile(defaultUrdfPath());
  return model;
}

inline VectorX vec(std::initializer_list<double> v) {
  VectorX x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) x[i++] = e;
  return x;
}

// Uniform in [0, 1) from the raw 32-bit output (independent of the library's distributions).
inline double unit(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

// A pose inside the joint limits, away from them by `margin` of each range.
inline VectorX randomPose(const Model& m, std::mt19937& rng, double margin = 0.1) {
  VectorX q(m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    const double lo = m.bodies[i].lower, hi = m.bodies[i].upper, r = hi - lo;
    q[i] = lo + margin * r + (1.0 - 2.0 * margin) * r * unit(rng);
  }
  return q;
}

inline VectorX randomVector(int n, std::mt19937& rng, double amplitude) {
  VectorX v(n);
  for (int i = 0; i < n; ++i) v[i] = amplitude * (2.0 * unit(rng) - 1.0);
  return v;
}

// Reference trajectory: q at t = k * sample_dt, k = 0..samples, from RK4 of
// qdd = forwardDynamics(q, qd, tau = 0) with step h (sample_dt an integer multiple of h).
struct Reference {
  double sample_dt = 0.0;
  std::vector<VectorX> q, qd;
};

inline Reference rk4Reference(const Model& m, const VectorX& q0, const VectorX& qd0, double duration, double h,
                              double sample_dt) {
  Data d(m);
  const int n = m.dof();
  const VectorX tau = VectorX::Zero(n);
  const long per_sample = static_cast<long>(sample_dt / h + 0.5);
  const long samples = static_cast<long>(duration / sample_dt + 0.5);
  Reference ref;
  ref.sample_dt = sample_dt;
  VectorX q = q0, qd = qd0, k1q, k1v(n), k2q, k2v(n), k3q, k3v(n), k4q, k4v(n), qt, vt;
  ref.q.push_back(q);
  ref.qd.push_back(qd);
  for (long s = 0; s < samples; ++s) {
    for (long k = 0; k < per_sample; ++k) {
      forwardDynamics(m, d, q, qd, tau, k1v);
      k1q = qd;
      qt = q + 0.5 * h * k1q;
      vt = qd + 0.5 * h * k1v;
      forwardDynamics(m, d, qt, vt, tau, k2v);
      k2q = vt;
      qt = q + 0.5 * h * k2q;
      vt = qd + 0.5 * h * k2v;
      forwardDynamics(m, d, qt, vt, tau, k3v);
      k3q = vt;
      qt = q + h * k3q;
      vt = qd + h * k3v;
      forwardDynamics(m, d, qt, vt, tau, k4v);
      k4q = vt;
      q += (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
      qd += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    ref.q.push_back(q);
    ref.qd.push_back(qd);
  }
  return ref;
}

}  // namespace singularis::test
