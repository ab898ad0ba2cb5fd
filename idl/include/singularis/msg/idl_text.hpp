// The IDL text of topic types, available at run time.
//
// A types library built by singularis_add_idl_types (idl/SingularisIdl.cmake) embeds its .idl
// files verbatim: the framework's own (frameworkIdlFiles(): Common, ComponentStatus,
// ControllerSwitch, ProcessState) and a plugin's. From such a table a program describes any of
// its types without the source tree: an MCAP recorder writes the text as the `omgidl` schema of a
// channel (framework::TopicType::idl). Not for the real-time path (these functions allocate).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace singularis::msg {

// One embedded IDL file.
struct IdlFile {
  const char* name;  // "Common.idl"
  const char* text;  // the file's text, verbatim
};

// The embedded files of one types library, in the order its build listed them.
struct IdlFiles {
  const IdlFile* files = nullptr;
  std::size_t count = 0;
};

// The framework's embedded files, dependencies first (Common.idl first).
IdlFiles frameworkIdlFiles();

// One struct type defined by the IDL files.
struct IdlType {
  std::string name;  // fully qualified, as DDS names it: "singularis::msg::CycleStamp"
  std::string file;  // the file that defines it: "Common.idl"
};

// Every struct type of `files`, in file order, then in order of definition.
std::vector<IdlType> idlTypes(IdlFiles files);
// Those of the framework's files.
const std::vector<IdlType>& idlTypes();

// The self-contained IDL text of a type of `files`, given its fully qualified name
// ("singularis::msg::ComponentStatus") or its short name ("ComponentStatus"): one IDL document
// that defines the type and everything it uses, without preprocessor directives, so any IDL
// parser reads it without include paths. It is the defining file preceded by every file it
// includes (transitively, each once, dependencies first), with the #include lines removed;
// comments are kept. An #include is looked up in `files`, then in the framework's files.
// Empty if the type is not defined in `files` or an included file is in neither.
std::string idlText(std::string_view type_name, IdlFiles files);
// The same for a type of the framework's files.
std::string idlText(std::string_view type_name);

// The verbatim text of one of the framework's files ("Common.idl"); empty if unknown.
std::string idlFileText(std::string_view file_name);

// The names of the framework's files, dependencies first.
std::vector<std::string> idlFileNames();

}  // namespace singularis::msg
