#include "singularis/framework/diagnostics.hpp"

namespace singularis::framework {

std::string SourceLocation::str() const {
  std::string s = file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  return s;
}

std::string Diagnostic::format() const {
  std::string s = where.str();
  s += severity == Severity::kError ? ": error: " : ": warning: ";
  if (!component.empty()) {
    s += "component '" + component + "'";
    if (!port.empty()) s += " port '" + port + "'";
    if (!parameter.empty()) s += " parameter '" + parameter + "'";
    s += ": ";
  } else if (!parameter.empty()) {
    s += "deployment parameter '" + parameter + "': ";
  }
  s += message;
  return s;
}

void Diagnostics::error(SourceLocation where, std::string component, std::string port, std::string message) {
  items_.push_back(
      {Diagnostic::Severity::kError, std::move(where), std::move(component), std::move(port), "", std::move(message)});
}

void Diagnostics::parameterError(SourceLocation where, std::string component, std::string parameter,
                                 std::string message) {
  Diagnostic d;
  d.where = std::move(where);
  d.component = std::move(component);
  d.parameter = std::move(parameter);
  d.message = std::move(message);
  items_.push_back(std::move(d));
}

void Diagnostics::warning(SourceLocation where, std::string component, std::string port, std::string message) {
  items_.push_back({Diagnostic::Severity::kWarning, std::move(where), std::move(component), std::move(port), "",
                    std::move(message)});
}

bool Diagnostics::hasErrors() const { return errorCount() > 0; }

std::size_t Diagnostics::errorCount() const {
  std::size_t n = 0;
  for (const Diagnostic& d : items_) n += d.severity == Diagnostic::Severity::kError;
  return n;
}

std::string Diagnostics::format() const {
  std::string s;
  for (const Diagnostic& d : items_) s += d.format() + "\n";
  return s;
}

}  // namespace singularis::framework
