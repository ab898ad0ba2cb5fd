// The paper's type of a singularity, measured rather than assumed (Oetomo & Ang, §2: a type-1
// singularity is one the null motion of the reduced task can carry the arm out of; at a type-2 one
// that motion is internal: it leaves the singularity's factor s unchanged and only realigns the
// singular direction). Issue 21, item 4.
//
// At a configuration q and a region (its factor s, ∇s and removed direction u, from either
// singularity model), the null motion of the reduced task is N = null(P J), P the rows kept
// (⟂ u): the joint motions the reduced task neither sees nor commands (one dimension on a 6-joint
// arm). The measure is the largest cosine between ∇s and a null motion,
//   c = ‖Π_N ∇s‖ / ‖∇s‖ ∈ [0, 1]   (Π_N the orthogonal projector onto N),
// i.e. how much of the rate at which s can change at all the null motion can produce. Type 1 when
// c ≥ type1_cosine, else type 2 (the generic model's rule and threshold, regions.hpp).
//
// Not for the control cycle (it allocates); for analysis, tests and docs.
#pragma once

#include "singularis/control/state.hpp"

namespace singularis {

struct SingularityTypeMeasure {
  double cosine = 0.0;     // c above
  int null_dim = 0;        // dim N
  VectorX null_motion;     // a unit null motion along which s changes fastest (Π_N ∇s normalised;
                           // the first basis vector of N when ∇s ⟂ N)
  double ds_along = 0.0;   // ∇s · null_motion: the rate of s per unit null motion
  int type = 1;
};

SingularityTypeMeasure measureSingularityType(const ModelState& ms, const Region& region, double type1_cosine = 0.03);

}  // namespace singularis
