// <operator> and <safety> of a deployment file: reading them into the model and checking them.
// Internal to the framework (deployment.cpp and deployment_check.cpp call them).
#pragma once

#include "singularis/framework/deployment.hpp"
#include "xml_document.hpp"

namespace singularis::framework::detail {

// Reads both. An <operator> with both or neither of participant and guid_prefix is an error here
// (and left out of the model).
void readGuards(const XmlDocument& doc, Deployment& d, Diagnostics& diag);

// An operator that is one of the deployment's own process participants; one declared twice; a
// warning for operators of a deployment without switch groups (nobody would answer them).
void checkGuards(const Deployment& d, Diagnostics& diag);

}  // namespace singularis::framework::detail
