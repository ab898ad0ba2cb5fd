// Singular-region detection (Oetomo & Ang §2.1): a threshold on each factor of det J.
#pragma once

#include "singularis/control/state.hpp"
#include "singularis/model/singularity.hpp"

#include <memory>
#include <string>

namespace singularis {

struct RegionDetectorConfig {
  // Thresholds s0 per factor. Wrist: |sin q5| (0.1 ≈ 5.7°, σmin/σmax ≈ 0.02 at qn's arm pose);
  // elbow and shoulder in metres (0.04 m ≈ 5.3° from the stretched elbow).
  double wrist = 0.10;
  double elbow = 0.04;
  double shoulder = 0.04;
  // Hysteresis, as a fraction of s0: a region entered at |s| <= s0 is left at |s| > s0 (1 + h).
  // Off by default: the paper's method has none.
  double hysteresis = 0.0;
  // Generic (SVD) detector: a region where σmin/σmax <= svd_threshold; its type.
  double svd_threshold = 0.02;
  int svd_type = 1;
};

class RegionDetector {
 public:
  virtual ~RegionDetector() = default;
  // Real-time: no allocation, no throw. Keeps the previous state for the hysteresis.
  virtual void update(const ModelState& ms, RegionState& out) = 0;
  virtual void reset() = 0;
};

// Analytic PUMA detector: factors of det J = a2 S5 (d4 C3 + a3 S3)(a2 C2 + a3 C23 − d4 S23).
//  wrist    type 2, direction: rotation about x4 = z3 × z4 (axes of joints 4 and 5), the paper's
//           "rotation around X of frame 4", coupled (as the paper observes) with the translation
//           that makes it the row of J that vanishes at q5 = 0: the left null vector of J there;
//  elbow    type 1, direction: translation along the line from the shoulder to the wrist centre;
//  shoulder type 1, direction: translation along the axis of joint 2 (normal to the arm's plane).
class PumaRegionDetector final : public RegionDetector {
 public:
  PumaRegionDetector(const PumaGeometry& geo, const RegionDetectorConfig& cfg, int dof = 6);
  void update(const ModelState& ms, RegionState& out) override;
  void reset() override { was_active_.fill(false); }

 private:
  PumaGeometry geo_;
  RegionDetectorConfig cfg_;
  std::array<bool, kMaxRegions> was_active_{};
  int dof_;
};

// Generic detector for any arm: one region where σmin/σmax of J is at most the threshold; its
// direction is the left singular vector of the smallest singular value (task space).
class SvdRegionDetector final : public RegionDetector {
 public:
  SvdRegionDetector(const RegionDetectorConfig& cfg, int dof);
  void update(const ModelState& ms, RegionState& out) override;
  void reset() override { was_active_ = false; }

 private:
  RegionDetectorConfig cfg_;
  JacobianSvd svd_;
  bool was_active_ = false;
  int dof_;
};

// The arm (joints 1-3) blocks of the Jacobian referred to the PUMA's wrist centre: v_wc = J11 q̇_arm
// (+ wrist terms that vanish there), w = J21 q̇_arm + ...; r = wrist centre − controlled point (W).
void wristCentreBlocks(const ModelState& ms, Matrix3d& J11, Matrix3d& J21, Vector3d& r);

// The PUMA detector when the model has the PUMA's structure, the SVD detector otherwise.
std::unique_ptr<RegionDetector> makeRegionDetector(const Model& model, const RegionDetectorConfig& cfg);

}  // namespace singularis
