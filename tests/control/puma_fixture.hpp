// The shipped PUMA model and its model state at the flange, shared by the control tests.
#pragma once

#include "singularis/control/state.hpp"
#include "singularis/model/model.hpp"

namespace singularis::test {

inline const Model& puma() {
  static const Model m = buildModelFromUrdfFile(defaultUrdfPath());
  return m;
}

// The model state of the flange (no tool offset) at q, qd.
inline ModelState pumaStateAt(const VectorX& q, const VectorX& qd) {
  const Model& m = puma();
  Data d(m);
  ModelState ms(m.dof());
  computeModelState(m, d, q, qd, m.frameIndex("flange"), Vector3d::Zero(), ms);
  return ms;
}

}  // namespace singularis::test
