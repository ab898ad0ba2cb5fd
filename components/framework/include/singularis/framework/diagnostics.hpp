// Errors and warnings about a deployment, each with the file, line, column, component and port.
#pragma once

#include <string>
#include <vector>

namespace singularis::framework {

struct SourceLocation {
  std::string file;         // as given (relative paths stay relative)
  int line = 0;             // 1-based; 0: unknown
  int column = 0;           // 1-based, in characters; 0: unknown
  std::string str() const;  // "file:line:column" (parts that are unknown are left out)
};

struct Diagnostic {
  enum class Severity { kError, kWarning };
  Severity severity = Severity::kError;
  SourceLocation where;
  std::string component;  // instance name, when the problem is about one
  std::string port;       // port name, when the problem is about one
  std::string parameter;  // parameter name, when the problem is about one
  std::string message;
  // "file:line:column: error: component 'c' port 'p': message" (or "... parameter 'x': ...")
  std::string format() const;
};

class Diagnostics {
 public:
  void error(SourceLocation where, std::string component, std::string port, std::string message);
  void warning(SourceLocation where, std::string component, std::string port, std::string message);
  void parameterError(SourceLocation where, std::string component, std::string parameter, std::string message);
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  bool hasErrors() const;
  std::size_t errorCount() const;
  const std::vector<Diagnostic>& items() const { return items_; }
  // Every diagnostic, one formatted line each.
  std::string format() const;

 private:
  std::vector<Diagnostic> items_;
};

}  // namespace singularis::framework
