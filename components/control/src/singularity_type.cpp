#include "singularis/control/singularity_type.hpp"

#include "singularis/control/controller.hpp"

#include <Eigen/SVD>

#include <cmath>

namespace singularis {

SingularityTypeMeasure measureSingularityType(const ModelState& ms, const Region& region, double type1_cosine) {
  SingularityTypeMeasure out;
  const int n = static_cast<int>(ms.J.cols());
  TaskDirections removed(6, 1);
  removed.col(0) = region.direction;
  ReducedTask rt;
  reducedTask(ms, removed, rt);
  const Eigen::MatrixXd Jr = rt.Jr;
  // N from the full SVD of Jr: the right singular vectors beyond its numerical rank.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jr, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-10 * (sv.size() > 0 ? sv[0] : 1.0);
  out.null_dim = n - rank;
  out.null_motion = VectorX::Zero(n);
  if (out.null_dim <= 0 || region.grad.size() != n) return out;
  const Eigen::MatrixXd Nb = svd.matrixV().rightCols(out.null_dim);  // orthonormal basis of N
  const Eigen::VectorXd g = region.grad;
  const Eigen::VectorXd proj = Nb * (Nb.transpose() * g);
  const double gn = g.norm();
  out.cosine = gn > 0.0 ? proj.norm() / gn : 0.0;
  out.null_motion = proj.norm() > 1e-14 * std::max(gn, 1.0) ? Eigen::VectorXd(proj.normalized()) : Eigen::VectorXd(Nb.col(0));
  out.ds_along = g.dot(out.null_motion);
  out.type = out.cosine >= type1_cosine ? 1 : 2;
  return out;
}

}  // namespace singularis
