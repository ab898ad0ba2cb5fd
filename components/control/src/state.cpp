#include "singularis/control/state.hpp"

namespace singularis {

ModelState::ModelState(int n)
    : q(VectorX::Zero(n)),
      qd(VectorX::Zero(n)),
      J(Matrix6X::Zero(6, n)),
      A(MatrixX::Identity(n, n)),
      b(VectorX::Zero(n)),
      g(VectorX::Zero(n)),
      qd_observed(VectorX::Zero(n)),
      disturbance(VectorX::Zero(n)) {
  axis_W.fill(Vector3d::UnitZ());
  origin_W.fill(Vector3d::Zero());
}

void computeModelState(const Model& model, Data& data, const VectorX& q, const VectorX& qd, int frame,
                       const Vector3d& p_F, ModelState& out) {
  const int n = model.dof();
  forwardKinematics(model, data, q);
  pointJacobian(model, data, q, frame, p_F, out.J);
  out.Jdot_qd = pointJdotQdot(model, data, q, qd, frame, p_F);
  massMatrix(model, data, q);
  nonlinearEffects(model, data, q, qd);
  out.q = q;
  out.qd = qd;
  out.A = data.A;
  out.b = data.b;
  out.g = data.g;
  Pose X_WF = framePose(model, data, q, frame);
  out.X_WE.R = X_WF.R;
  out.X_WE.p = X_WF * p_F;
  out.twist.noalias() = out.J * qd;
  for (int j = 0; j < n; ++j) {
    out.axis_W[j] = data.X_WB[j].R * model.bodies[j].axis;
    out.origin_W[j] = data.X_WB[j].p;
  }
}

}  // namespace singularis
