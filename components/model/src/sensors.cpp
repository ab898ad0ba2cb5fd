#include "singularis/model/sensors.hpp"

#include <cmath>

namespace singularis {

void quantizeEncoders(const Model& model, double counts_per_rev, const VectorX& q_true, VectorX& q_measured) {
  q_measured = q_true;
  if (!(counts_per_rev > 0.0)) return;
  for (int i = 0; i < model.dof(); ++i) {
    const double G = std::abs(model.bodies[i].motor.gear_ratio);
    const double res = 2.0 * M_PI / (counts_per_rev * (G > 0.0 ? G : 1.0));
    q_measured[i] = std::round(q_true[i] / res) * res;
  }
}

void addPointMass(Model& model, int frame, double mass, const Vector3d& p_F) {
  const Frame& f = model.frames.at(static_cast<size_t>(frame));
  if (f.body < 0) throw ModelError(model.source + ": cannot add a payload to the base frame '" + f.name + "'");
  if (!(mass >= 0.0)) throw ModelError(model.source + ": payload mass must be >= 0");
  model.bodies[f.body].addInertia(mass, f.X_BF * p_F, Matrix3d::Zero());
}

}  // namespace singularis
