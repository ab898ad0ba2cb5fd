// Singularis robot model: an immutable description of a serial chain, built once from URDF.
//
// Pure math: Eigen, urdfdom and tinyxml2 only; no DDS, no ODE. Units are SI (m, kg, s, rad, N m).
// Conventions: every pose is X_AB = (R_AB, p_AB_A): the frame B seen from A. Spatial vectors are
// [linear; angular] in the rows of a Jacobian, as the URDF/ROS world and the paper write them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <cstdint>
#include <string>
#include <vector>

namespace singularis {

// Upper bound on the number of moving joints. Every per-joint vector and matrix in Data has this
// as its compile-time maximum, so no algorithm ever touches the heap.
inline constexpr int kMaxDof = 12;

using VectorX = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using MatrixX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;
using MatrixX6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxDof, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// A rigid transform X_AB: rotation R_AB and origin p_AB_A of frame B, both expressed in A.
struct Pose {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();

  Pose operator*(const Pose& X_BC) const { return {R * X_BC.R, p + R * X_BC.p}; }
  Vector3d operator*(const Vector3d& p_BQ) const { return p + R * p_BQ; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

// Thrown while building a model. The message names the file (and line where known), the link or
// joint at fault and what was expected.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Motor data of one joint, from its <transmission>/<actuator> (Drake's elements and ours).
struct Motor {
  double gear_ratio = 1.0;       // G (signed, as the toolbox gives it), joint/motor speed ratio
  double rotor_inertia = 0.0;    // Jm, kg m^2, motor side
  double viscous = 0.0;          // B, N m s/rad, motor side
  double coulomb_positive = 0.0; // Tc+, N m, motor side (friction magnitude for qd > 0)
  double coulomb_negative = 0.0; // Tc-, N m, motor side (negative number, for qd < 0)
  // Joint-side quantities derived from the above.
  double armature() const { return gear_ratio * gear_ratio * rotor_inertia; }  // G^2 Jm
};

// One moving body of the chain and the revolute joint that moves it.
struct Body {
  std::string link_name;
  std::string joint_name;
  Pose X_PJ;                    // joint frame in the parent body's frame (fixed joints folded in)
  Vector3d axis = Vector3d::UnitZ();  // unit joint axis in the joint (= body) frame
  // Inertia of everything rigidly attached to this body (fixed children lumped), in body frame.
  double mass = 0.0;
  Vector3d com = Vector3d::Zero();          // centre of mass, body frame
  Matrix3d inertia_com = Matrix3d::Zero();  // rotational inertia about the COM, body-frame axes
  bool has_inertial = false;                // the URDF link (or a lumped child) had <inertial>
  double lower = 0.0, upper = 0.0;          // position limits, rad
  double effort = 0.0;                      // effort limit, N m (0: none given)
  double velocity = 0.0;                    // velocity limit, rad/s (0: none given)
  Motor motor;

  // Lumps a rigid inertia (mass, centre of mass and rotational inertia about it, body frame) into
  // this body: the parallel-axis theorem about the new common centre of mass.
  void addInertia(double m, const Vector3d& c, const Matrix3d& I_c);
};

// A named frame rigidly attached to a body (every URDF link is one). body == -1: the base.
struct Frame {
  std::string name;
  int body = -1;
  Pose X_BF;  // frame in its body's frame
};

// The robot: built once, never changed by any algorithm.
struct Model {
  std::string name;
  std::string source;               // file the model came from (or "<string>")
  std::string base_link;
  std::vector<Body> bodies;         // in chain order: bodies[i] is moved by joint i
  std::vector<Frame> frames;        // every URDF link, by name
  Vector3d gravity_W{0.0, 0.0, -9.81};

  int dof() const { return static_cast<int>(bodies.size()); }
  // Index of a frame by name; throws ModelError naming the frame and listing the valid ones.
  int frameIndex(const std::string& name) const;
  // Index of the frame at the end of the chain (the deepest link).
  int tipFrame() const { return static_cast<int>(frames.size()) - 1; }
  VectorX armature() const;
  VectorX effortLimits() const;
};

// Builds a model from a URDF file or string. The chain runs from the root link to the single leaf
// (a URDF where any link has two children is refused as "not a serial chain"). Fixed joints are
// folded: their links become frames and their inertia is lumped into the moving parent body.
// Supported joint types: revolute, continuous, fixed. Throws ModelError.
//
// Physically impossible robots are refused, naming the file, line, link or joint, field and value:
// a link with <inertial> needs a finite mass > 0 and a finite, positive-definite inertia whose
// principal moments obey the triangle inequality (relative tolerance 1e-6; a link may waive that
// one check with <singularis:triangle_inequality_waived reason="..."/>); a revolute or prismatic
// <limit> needs finite lower <= upper; a given effort or velocity must be finite and > 0. A link
// without <inertial> is a massless frame (a flange, a tool point): accepted; the plant refuses a
// moving body with no mass at all.
Model buildModelFromUrdfFile(const std::string& path);
Model buildModelFromUrdfString(const std::string& xml, const std::string& source_name = "<string>");

// Why `path` must not be read as a configuration file of at most `max_bytes` (`what`: "a URDF
// file"): not a regular file (a device such as /dev/zero, a directory) or too large; empty when it
// may be read (or does not exist: opening it says so).
std::string fileRefusal(const std::string& path, std::uintmax_t max_bytes, const char* what);

// The directory of the shipped data (it holds deploy/: robots, scenarios, profiles, schema,
// deployments): $SINGULARIS_DATA_DIR if set, else share/singularis beside the bin/ or lib/ that holds
// the running program or library (an installed prefix, or the build tree). Throws ModelError when
// there is none.
std::string dataDirectory();
// The URDF shipped with the project (PUMA 560, Corke's standard DH, base at the shoulder).
std::string defaultUrdfPath();

}  // namespace singularis
