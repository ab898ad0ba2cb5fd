#include "singularis/model/singularity.hpp"

#include "singularis/model/dynamics.hpp"

#include <Eigen/LU>

#include <cmath>
#include <string>

namespace singularis {

PumaGeometry pumaGeometryFromModel(const Model& model) {
  if (model.dof() != 6) throw ModelError(model.source + ": the PUMA factors need 6 joints, the model has " +
                                         std::to_string(model.dof()));
  auto expectStandard = [&](int j) {
    const Pose& X = model.bodies[j].X_PJ;
    if (std::abs(X.p.y()) > 1e-9 || !(model.bodies[j].axis - Vector3d::UnitZ()).isZero(1e-12))
      throw ModelError(model.source + ": joint '" + model.bodies[j].joint_name +
                       "': origin is not a standard-DH transform Tz(d) Tx(a) Rx(alpha) with a z axis");
  };
  for (int j = 0; j < 6; ++j) expectStandard(j);
  PumaGeometry g;
  g.a2 = model.bodies[2].X_PJ.p.x();  // origin of joint 3 = F_2 = Tz(d2) Tx(a2) Rx(alpha2)
  g.a3 = model.bodies[3].X_PJ.p.x();  // origin of joint 4 = F_3
  g.d4 = model.bodies[4].X_PJ.p.z();  // origin of joint 5 = F_4
  // The structure test above is necessary, not sufficient: check the factorisation itself at a
  // few poses, with the Jacobian of the last body referred to the wrist centre (the origin of
  // joint 6's frame, where the axes of joints 4, 5 and 6 meet).
  Data data(model);
  Matrix6X J;
  const int wrist_frame = model.frameIndex(model.bodies[5].link_name);
  const double poses[3][6] = {{0.1, 0.7, -0.5, 0.3, 0.9, -0.2}, {-1.0, 1.9, -2.2, 1.4, -0.6, 2.0},
                              {2.0, -0.3, 0.4, -1.1, 1.3, 0.5}};
  for (const auto& pose : poses) {
    VectorX q(6);
    for (int i = 0; i < 6; ++i) q[i] = pose[i];
    pointJacobian(model, data, q, wrist_frame, Vector3d::Zero(), J);
    const double det = detJacobian(J), analytic = pumaDetJacobian(g, pumaSingularityFactors(g, q));
    if (!(std::abs(det - analytic) <= 1e-9 * (1.0 + std::abs(det))))
      throw ModelError(model.source + ": not a PUMA-like arm: det J = " + std::to_string(det) +
                       " but the PUMA factorisation gives " + std::to_string(analytic));
  }
  return g;
}

PumaFactors pumaSingularityFactors(const PumaGeometry& geo, const VectorX& q) {
  PumaFactors f;
  f.wrist = std::sin(q[4]);
  f.elbow = geo.d4 * std::cos(q[2]) + geo.a3 * std::sin(q[2]);
  f.shoulder = geo.a2 * std::cos(q[1]) + geo.a3 * std::cos(q[1] + q[2]) - geo.d4 * std::sin(q[1] + q[2]);
  return f;
}

double pumaDetJacobian(const PumaGeometry& geo, const PumaFactors& f) {
  return geo.a2 * f.wrist * f.elbow * f.shoulder;
}

double detJacobian(const Matrix6X& J) {
  if (J.cols() != 6) return std::nan("");
  const Matrix6 J6 = J;
  return J6.partialPivLu().determinant();
}

void JacobianSvd::compute(const Matrix6X& J) {
  svd.compute(J);
  values.setZero();
  const auto s = svd.singularValues();
  for (Eigen::Index i = 0; i < s.size() && i < 6; ++i) values[i] = s[i];
  U = svd.matrixU();
}

}  // namespace singularis
