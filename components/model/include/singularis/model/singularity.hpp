// Singularity measures of a 6-joint arm: the PUMA's analytic det(J) factors, the numerical
// determinant and the singular value decomposition of any arm's Jacobian.
#pragma once

#include "singularis/model/model.hpp"

#include <Eigen/SVD>

namespace singularis {

// The standard-DH lengths that the PUMA's det(J) factors need (m).
struct PumaGeometry {
  double a2 = 0.0;  // upper-arm length
  double a3 = 0.0;  // elbow offset
  double d4 = 0.0;  // forearm length
};

// Reads a2, a3 and d4 from a model with the PUMA's structure (six revolute joints, standard-DH
// frames as in the shipped URDF). Throws ModelError naming the joint whose origin does not fit.
PumaGeometry pumaGeometryFromModel(const Model& model);

// The three factors of det J = a2 * S5 * (d4 C3 + a3 S3) * (a2 C2 + a3 C23 - d4 S23).
struct PumaFactors {
  double wrist = 0.0;     // S5
  double elbow = 0.0;     // d4 C3 + a3 S3       (m)
  double shoulder = 0.0;  // a2 C2 + a3 C23 - d4 S23   (m)
};

PumaFactors pumaSingularityFactors(const PumaGeometry& geo, const VectorX& q);

// a2 * wrist * elbow * shoulder: the analytic determinant of the flange Jacobian.
double pumaDetJacobian(const PumaGeometry& geo, const PumaFactors& f);

// Numerical determinant of a square 6x6 Jacobian (6-joint arms only).
double detJacobian(const Matrix6X& J);

// Singular value decomposition of J (6 x n): values descending, U's columns are task-space
// directions (rows [v; w]), V's columns joint-space directions. Preallocated: no heap use.
struct JacobianSvd {
  JacobianSvd() = default;
  void compute(const Matrix6X& J);
  Eigen::JacobiSVD<Matrix6X> svd{6, kMaxDof, Eigen::ComputeFullU | Eigen::ComputeFullV};
  Vector6 values = Vector6::Zero();   // padded with zeros when n < 6
  Matrix6 U = Matrix6::Identity();
};

}  // namespace singularis
