#include "singularis/framework/parameter.hpp"

#include "singularis/framework/component.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace singularis::framework {

const char* toString(ParameterKind kind) {
  switch (kind) {
    case ParameterKind::kDouble:
      return "double";
    case ParameterKind::kInt:
      return "int";
    case ParameterKind::kBool:
      return "bool";
    case ParameterKind::kString:
      return "string";
    case ParameterKind::kEnum:
      return "enum";
  }
  return "?";
}

const char* toString(ParameterRole role) {
  switch (role) {
    case ParameterRole::kNone:
      return "none";
    case ParameterRole::kResultFile:
      return "result file";
  }
  return "?";
}

bool ParameterBase::set(std::string_view text, std::string& error) {
  if (!parse(text, error)) return false;
  set_ = true;
  return true;
}

void ParameterBase::reset() {
  restoreDefault();
  set_ = false;
}

namespace {

// Shortest text that reads back as the same value ("10", "0.001", "1e-09").
std::string formatDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

template <class T>
std::string numberText(T v) {
  if constexpr (std::is_same_v<T, double>) {
    return formatDouble(v);
  } else {
    return std::to_string(v);
  }
}

template <class T>
std::string rangeText(const Range<T>& r) {
  if (r.min && r.max) {
    return std::string(r.min_exclusive ? "(" : "[") + numberText(*r.min) + ", " + numberText(*r.max) +
           (r.max_exclusive ? ")" : "]");
  }
  if (r.min) return std::string(r.min_exclusive ? "> " : ">= ") + numberText(*r.min);
  if (r.max) return std::string(r.max_exclusive ? "< " : "<= ") + numberText(*r.max);
  return "any";
}

template <class T>
bool inRange(const Range<T>& r, T v) {
  if (r.min && (r.min_exclusive ? !(v > *r.min) : !(v >= *r.min))) return false;
  if (r.max && (r.max_exclusive ? !(v < *r.max) : !(v <= *r.max))) return false;
  return true;
}

std::string quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

bool parseDouble(std::string_view text, double& out, std::string& error) {
  const std::string s(text);
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front())) ||
      std::isspace(static_cast<unsigned char>(s.back()))) {
    error = quoted(text) + " is not a number";
    return false;
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) {
    error = quoted(text) + " is not a number";
    return false;
  }
  if (!std::isfinite(v) || errno == ERANGE) {
    error = quoted(text) + " is not a finite number";
    return false;
  }
  out = v;
  return true;
}

bool parseInt(std::string_view text, int& out, std::string& error) {
  const std::string s(text);
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) {
    error = quoted(text) + " is not an integer";
    return false;
  }
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size()) {
    error = quoted(text) + " is not an integer";
    return false;
  }
  if (errno == ERANGE || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    error = quoted(text) + " does not fit in an int";
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

}  // namespace

template <class T>
bool Parameter<T>::parse(std::string_view text, std::string& error) {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
    T v{};
    bool ok;
    if constexpr (std::is_same_v<T, double>) {
      ok = parseDouble(text, v, error);
    } else {
      ok = parseInt(text, v, error);
    }
    if (!ok) return false;
    if (!inRange(range_, v)) {
      error = numberText(v) + " is out of range " + rangeText(range_);
      return false;
    }
    value_ = v;
    return true;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "1") {
      value_ = true;
    } else if (text == "false" || text == "0") {
      value_ = false;
    } else {
      error = quoted(text) + " is not a boolean (true, false, 1 or 0)";
      return false;
    }
    return true;
  } else {
    value_ = std::string(text);
    return true;
  }
}

template <class T>
std::string Parameter<T>::constraintText() const {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
    return rangeText(range_);
  } else if constexpr (std::is_same_v<T, bool>) {
    return "true|false";
  } else {
    return "any text";
  }
}

template <class T>
std::string Parameter<T>::valueText() const {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
    return numberText(value_);
  } else if constexpr (std::is_same_v<T, bool>) {
    return value_ ? "true" : "false";
  } else {
    return value_;
  }
}

template class Parameter<double>;
template class Parameter<int>;
template class Parameter<bool>;
template class Parameter<std::string>;

bool EnumParameter::parse(std::string_view text, std::string& error) {
  for (std::size_t i = 0; i < choices_.size(); ++i) {
    if (choices_[i] == text) {
      index_ = static_cast<int>(i);
      return true;
    }
  }
  error = quoted(text) + " is not one of " + constraintText().substr(7);
  return false;
}

std::string EnumParameter::constraintText() const {
  std::string s = "one of ";
  for (std::size_t i = 0; i < choices_.size(); ++i) s += (i ? "|" : "") + choices_[i];
  return s;
}

template <class T>
void Component::declareParameter(Parameter<T>& p, std::string name, typename detail::Identity<T>::type default_value,
                                 std::string description, Range<T> range) {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
    if (!inRange(range, default_value))
      throw std::logic_error("parameter '" + name + "': default " + numberText(default_value) + " is out of range " +
                             rangeText(range));
    p.default_text_ = numberText(default_value);
  } else if constexpr (std::is_same_v<T, bool>) {
    p.default_text_ = default_value ? "true" : "false";
  } else {
    p.default_text_ = default_value;
  }
  p.default_ = default_value;
  p.value_ = default_value;
  p.range_ = range;
  constexpr ParameterKind kind = std::is_same_v<T, double> ? ParameterKind::kDouble
                                 : std::is_same_v<T, int>  ? ParameterKind::kInt
                                 : std::is_same_v<T, bool> ? ParameterKind::kBool
                                                           : ParameterKind::kString;
  addParameter(p, std::move(name), std::move(description), kind, false);
}

template <class T>
void Component::declareRequiredParameter(Parameter<T>& p, std::string name, std::string description, Range<T> range) {
  p.default_ = T{};
  p.value_ = T{};
  p.range_ = range;
  p.default_text_.clear();
  constexpr ParameterKind kind = std::is_same_v<T, double> ? ParameterKind::kDouble
                                 : std::is_same_v<T, int>  ? ParameterKind::kInt
                                 : std::is_same_v<T, bool> ? ParameterKind::kBool
                                                           : ParameterKind::kString;
  addParameter(p, std::move(name), std::move(description), kind, true);
}

void Component::declareParameter(Parameter<std::string>& p, std::string name, std::string default_value,
                                 std::string description, ParameterRole role) {
  if (role != ParameterRole::kNone)
    for (const ParameterBase* q : parameters_)
      if (q->role() == role)
        throw std::logic_error("parameter '" + name + "': parameter '" + q->name() + "' already has the role " +
                               toString(role));
  declareParameter<std::string>(p, std::move(name), std::move(default_value), std::move(description));
  p.role_ = role;
}

void Component::declareParameter(EnumParameter& p, std::string name, std::string default_value,
                                 std::vector<std::string> choices, std::string description) {
  if (choices.empty()) throw std::logic_error("parameter '" + name + "': an enum needs at least one choice");
  int index = -1;
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (choices[i] == default_value) index = static_cast<int>(i);
  if (index < 0) throw std::logic_error("parameter '" + name + "': default '" + default_value + "' is not a choice");
  p.choices_ = std::move(choices);
  p.index_ = p.default_index_ = index;
  p.default_text_ = default_value;
  addParameter(p, std::move(name), std::move(description), ParameterKind::kEnum, false);
}

void Component::declareDeploymentWide(ParameterBase& p) {
  bool mine = false;
  for (const ParameterBase* q : parameters_) mine = mine || q == &p;
  if (!mine) throw std::logic_error("declareDeploymentWide: parameter '" + p.name() + "' is not declared by this component");
  p.deployment_wide_ = true;
}

void Component::addParameter(ParameterBase& p, std::string name, std::string description, ParameterKind kind,
                             bool required) {
  if (!isIdentifier(name)) throw std::logic_error("parameter name '" + name + "' is not an identifier");
  if (findParameter(name) != nullptr) throw std::logic_error("parameter '" + name + "' declared twice");
  p.name_ = std::move(name);
  p.description_ = std::move(description);
  p.kind_ = kind;
  p.required_ = required;
  p.role_ = ParameterRole::kNone;
  p.set_ = false;
  parameters_.push_back(&p);
}

#define SINGULARIS_INSTANTIATE(T)                                                                              \
  template void Component::declareParameter<T>(Parameter<T>&, std::string, typename detail::Identity<T>::type, \
                                               std::string, Range<T>);                                         \
  template void Component::declareRequiredParameter<T>(Parameter<T>&, std::string, std::string, Range<T>);
SINGULARIS_INSTANTIATE(double)
SINGULARIS_INSTANTIATE(int)
SINGULARIS_INSTANTIATE(bool)
SINGULARIS_INSTANTIATE(std::string)
#undef SINGULARIS_INSTANTIATE

}  // namespace singularis::framework
