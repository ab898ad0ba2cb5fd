// Physical sanity of a URDF, checked before a model is built from it (model-library internal).
//
// Every link with <inertial>: mass finite and > 0; inertia finite, positive definite, and its
// principal moments obeying the triangle inequality (each at most the sum of the other two, with a
// relative tolerance of kTriangleTolerance of their sum: a thin plate is on the edge). A link
// without <inertial> is a massless frame (a flange, a tool point): accepted here; the plant refuses a
// moving body that has no mass at all. Every revolute or prismatic joint's <limit>: lower <= upper,
// both finite; effort and velocity > 0 and finite wherever a <limit> gives them.
//
// A link may waive the triangle inequality, and only that, with
//   <singularis:triangle_inequality_waived reason="..."/>
// (a published parameter set that violates it, kept because the dynamics are compared with it).
#pragma once

#include <tinyxml2.h>
#include <urdf_model/model.h>

#include <string>

namespace singularis::detail {

inline constexpr double kTriangleTolerance = 1e-6;

// Throws ModelError "FILE:LINE: link 'NAME': FIELD VALUE: expected ..." for the first violation.
void checkPhysicalSanity(const urdf::ModelInterface& model, const tinyxml2::XMLDocument& doc, const std::string& src);

}  // namespace singularis::detail
