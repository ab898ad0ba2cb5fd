// The singularity model (Oetomo & Ang §2.1): which singular regions there are, their type, their
// singular directions, the gradient that drives type-1 null motion and what type-2 null motion
// needs. Two implementations: the PUMA's analytic factors of det J, and a generic one from the SVD
// of J for any serial arm. The deployment (scenario <regions model>, region_detector `model`)
// names which one; the PUMA model on a robot it does not fit is an error, never a fallback.
#pragma once

#include "singularis/control/state.hpp"
#include "singularis/control/trajectory.hpp"
#include "singularis/model/singularity.hpp"

#include <memory>
#include <string>

namespace singularis {

enum class SingularityModelKind { Puma, Svd };
const char* singularityModelName(SingularityModelKind k);
bool parseSingularityModel(const std::string& name, SingularityModelKind& k);  // "puma" | "svd"

struct RegionDetectorConfig {
  SingularityModelKind model = SingularityModelKind::Puma;
  // Thresholds s0 per factor. Wrist: |sin q5| (0.1 ≈ 5.7°, σmin/σmax ≈ 0.02 at qn's arm pose);
  // elbow and shoulder in metres (0.04 m ≈ 5.3° from the stretched elbow).
  double wrist = 0.10;
  double elbow = 0.04;
  double shoulder = 0.04;
  // Hysteresis, as a fraction of s0: a region entered at |s| <= s0 is left at |s| > s0 (1 + h).
  // Off by default: the paper's method has none.
  double hysteresis = 0.0;
  // Generic (SVD) model: a region where σmin/σmax <= svd_threshold. Its type is decided at the entry
  // from whether the null joint motion (v of σmin) changes σmin: type 1 if |∇σ · v| >= svd_type1_cosine
  // ‖∇σ‖, else type 2 (held while the region is active).
  double svd_threshold = 0.02;
  double svd_type1_cosine = 0.03;  // at the PUMA's singularities: wrist 0.006, shoulder 0.08, elbow 0.80
  // PUMA model: the type its shoulder is handled as. 1 (default): the paper's reading (the null
  // motion moves s, measured c = 0.081: singularity_type.hpp); 2: handled as type 2 (its null motion
  // turns the singular direction, joint 2's axis, with joint 1: the generic servo along the reduced
  // task's null motion until the direction is orthogonal to the desired motion; docs/method.md).
  int shoulder_type = 1;
};

class SingularityModel {
 public:
  virtual ~SingularityModel() = default;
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
class PumaSingularityModel final : public SingularityModel {
 public:
  PumaSingularityModel(const PumaGeometry& geo, const RegionDetectorConfig& cfg, int dof = 6);
  void update(const ModelState& ms, RegionState& out) override;
  void reset() override { was_active_.fill(false); }

 private:
  PumaGeometry geo_;
  RegionDetectorConfig cfg_;
  std::array<bool, kMaxRegions> was_active_{};
  int dof_;
};

// Generic model for any serial arm (revolute joints): one region where σmin/σmax of J is at most
// the threshold. Direction: the left singular vector u of σmin. Gradient: ∂(σmin/σmax)/∂q from
// ∂σ/∂q_i = uᵀ (∂J/∂q_i) v with the geometric Jacobian's closed-form derivative. Type: numerical
// (see RegionDetectorConfig). Type-2 data: v and du/ds along it (first-order SVD perturbation).
class SvdSingularityModel final : public SingularityModel {
 public:
  SvdSingularityModel(const RegionDetectorConfig& cfg, int dof);
  void update(const ModelState& ms, RegionState& out) override;
  void reset() override { was_active_ = false; }

 private:
  RegionDetectorConfig cfg_;
  JacobianSvd svd_;
  bool was_active_ = false;
  int type_ = 1;
  int dof_;
  Matrix6X dJ_;  // scratch: ∂J/∂q_i · v (6 x n)
};

// ∂J/∂q_i of the geometric Jacobian of point p (revolute joints, W frame, rows [v; ω]), from the
// joint axes z_j and columns Jv_j: for j >= i, ∂Jv_j = z_i × Jv_j, ∂Jω_j = z_i × z_j; for j < i,
// ∂Jv_j = z_j × Jv_i, ∂Jω_j = 0. No allocation.
void jacobianDerivative(const ModelState& ms, int i, Matrix6X& dJ);

// The type-2 null-space acceleration of a region (added to qdd0, times `weight`): for the PUMA
// model's wrist, turn joint 4 until x4 ⟂ the rotation the wrist must supply; for the generic model,
// move along the region's null_motion until uᵀ ẋ_d = 0 (to first order, with direction_rate).
// `bounded`: blend's rate- and acceleration-bounded servo instead of the paper's stiff potential.
struct Type2Servo {
  double gain = 6400.0;       // k, 1/s²
  bool bounded = false;
  double max_rate = 1.0;      // rad/s
  double max_acceleration = 30.0;  // rad/s²
};
void type2NullAcceleration(const ModelState& ms, const Region& r, const TaskReference& ref, const Type2Servo& servo,
                           double weight, VectorX& qdd0);

// The arm (joints 1-3) blocks of the Jacobian referred to the PUMA's wrist centre: v_wc = J11 q̇_arm
// (+ wrist terms that vanish there), w = J21 q̇_arm + ...; r = wrist centre − controlled point (W).
void wristCentreBlocks(const ModelState& ms, Matrix3d& J11, Matrix3d& J21, Vector3d& r);

// The model cfg.model names. Throws ModelError (naming the joint that does not fit) for the PUMA
// model on a robot without the PUMA's structure.
std::unique_ptr<SingularityModel> makeSingularityModel(const Model& model, const RegionDetectorConfig& cfg);

}  // namespace singularis
