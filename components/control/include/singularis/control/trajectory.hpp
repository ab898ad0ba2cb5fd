// Task-space point-to-point trajectories: position and orientation with quintic time scaling.
//
// Pure math (Eigen). Frames: everything in the base frame W; angular velocity and acceleration are
// world-frame vectors (rad/s, rad/s^2), positions in m.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace singularis {

// A desired task-space state at one instant: x_d, ẋ_d, ẍ_d of the controlled point.
struct TaskReference {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();   // position, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();   // linear velocity, m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();   // linear acceleration, m/s^2
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();  // orientation (unit quaternion)
  Eigen::Vector3d w = Eigen::Vector3d::Zero();   // angular velocity, rad/s, W frame
  Eigen::Vector3d wd = Eigen::Vector3d::Zero();  // angular acceleration, rad/s^2, W frame
};

// Rotation vector of a unit quaternion (log map), the shorter way round.
Eigen::Vector3d quaternionLog(const Eigen::Quaterniond& q);
// Unit quaternion of a rotation vector (exp map).
Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& phi);
// Right Jacobian of SO(3) at phi and its inverse: body angular velocity = Jr(phi) phi_dot.
Eigen::Matrix3d so3RightJacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d so3RightJacobianInverse(const Eigen::Vector3d& phi);

// Quintic boundary-value polynomial on [0, T]: from (x0, v0, a0) to (x1, 0, 0), per coordinate.
// With v0 = a0 = 0 it is the classic minimum-jerk scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵.
template <int N>
struct Quintic {
  using Vec = Eigen::Matrix<double, N, 1>;
  Vec c[6];  // x(t) = Σ c_k t^k
  double T = 1.0;

  void plan(const Vec& x0, const Vec& v0, const Vec& a0, const Vec& x1, double duration) {
    T = duration;
    const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
    const Vec d = x1 - x0;
    c[0] = x0;
    c[1] = v0;
    c[2] = 0.5 * a0;
    c[3] = (20 * d - (12 * v0) * T - (3 * a0) * T2) / (2 * T3);
    c[4] = (-30 * d + (16 * v0) * T + (3 * a0) * T2) / (2 * T4);
    c[5] = (12 * d - (6 * v0) * T - a0 * T2) / (2 * T5);
  }
  // Value, first and second derivative at t (clamped to [0, T]: at rest at the goal after T).
  void eval(double t, Vec& x, Vec& v, Vec& a) const {
    if (t <= 0.0) {
      x = c[0];
      v = c[1];
      a = 2 * c[2];
      return;
    }
    if (t >= T) {  // at rest at the goal
      const double e = T;
      x = c[0] + e * (c[1] + e * (c[2] + e * (c[3] + e * (c[4] + e * c[5]))));
      v.setZero();
      a.setZero();
      return;
    }
    x = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    v = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
    a = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
  }
};

// A point-to-point move of position and orientation starting at time t0.
//  - From rest: position by the quintic scaling, orientation by slerp with the same scaling.
//  - From a moving state (re-planning): position by the quintic from (p, v, a) to the goal;
//    orientation as R(t) = R_goal exp(φ(t)) with φ a quintic from (log(R_goal⁻¹ R0), φ̇0, 0) to 0,
//    φ̇0 = Jr(φ0)⁻¹ ω_body: continuous in orientation and angular velocity.
class TaskTrajectory {
 public:
  TaskTrajectory() = default;
  // Rest-to-rest move.
  static TaskTrajectory fromRest(double t0, double duration, const Eigen::Vector3d& p0, const Eigen::Quaterniond& R0,
                                 const Eigen::Vector3d& p1, const Eigen::Quaterniond& R1);
  // Move from a non-rest state (the current one) to rest at the goal.
  static TaskTrajectory fromState(double t0, double duration, const TaskReference& start, const Eigen::Vector3d& p1,
                                  const Eigen::Quaterniond& R1);

  TaskReference at(double t) const;  // constant (at the goal, at rest) after the end
  double startTime() const { return t0_; }
  double duration() const { return pos_.T; }
  double endTime() const { return t0_ + pos_.T; }
  const Eigen::Vector3d& goalPosition() const { return p1_; }
  const Eigen::Quaterniond& goalOrientation() const { return R1_; }

 private:
  double t0_ = 0.0;
  bool slerp_ = true;
  Quintic<3> pos_;
  Quintic<3> phi_;           // re-planned orientation coordinates (slerp_ == false)
  Quintic<1> s_;             // slerp scaling (slerp_ == true)
  Eigen::Quaterniond R0_ = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond R1_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p1_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_angle_ = Eigen::Vector3d::Zero();  // log(R0⁻¹ R1), body frame of R0
};

}  // namespace singularis
