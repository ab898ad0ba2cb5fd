// Joint sensor models: what a controller measures of the true joint state.
#pragma once

#include "singularis/model/model.hpp"

namespace singularis {

// Incremental encoders on the motor shafts: counts_per_rev counts per motor revolution, so the
// joint-side resolution of joint i is 2π / (counts_per_rev |G_i|). The measured angle is the true
// angle rounded to the nearest count. counts_per_rev <= 0: exact measurement. No allocation.
void quantizeEncoders(const Model& model, double counts_per_rev, const VectorX& q_true, VectorX& q_measured);

// A point mass at p_F (in frame `frame`), lumped into the frame's body: an unmodelled payload for
// a plant whose controllers do not know it. Throws ModelError for the base frame or mass < 0.
void addPointMass(Model& model, int frame, double mass, const Vector3d& p_F);

}  // namespace singularis
