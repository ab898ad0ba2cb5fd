// The IDL text of the Singularis topic types, available at run time.
//
// The .idl files of idl/ are embedded in singularis_idl when it is built, so that a program can
// describe any topic type without the source tree: an MCAP recorder writes it as the `omgidl`
// schema of a channel, a tool prints it. Not for the real-time path (these functions allocate).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace singularis::msg {

// One struct type defined by the IDL files.
struct IdlType {
  std::string name;  // fully qualified, as DDS names it: "singularis::msg::JointState"
  std::string file;  // the file that defines it: "JointState.idl"
};

// Every struct type of the IDL files, in file order, then in order of definition.
const std::vector<IdlType>& idlTypes();

// The self-contained IDL text of a type, given its fully qualified name
// ("singularis::msg::JointState") or its short name ("JointState"): one IDL document that defines
// the type and everything it uses, without preprocessor directives, so any IDL parser reads it
// without include paths. It is the defining file preceded by every file it includes (transitively,
// each once, dependencies first), with the #include lines removed; comments are kept.
// Empty if the type is unknown.
std::string idlText(std::string_view type_name);

// The verbatim text of one embedded IDL file ("JointState.idl"); empty if unknown.
std::string idlFileText(std::string_view file_name);

// The names of the embedded IDL files, dependencies first.
std::vector<std::string> idlFileNames();

}  // namespace singularis::msg
