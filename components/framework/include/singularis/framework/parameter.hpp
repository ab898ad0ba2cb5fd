// Typed, validated component parameters.
//
// A component declares each parameter once, in its constructor (Component::declareParameter),
// with a name, a type, a default (or none: required), an optional range or set of choices and a
// description. The deployment sets them from text (<param name= value=>) before configure(); the
// text is parsed strictly ("1o0" is not a number) and checked against the range, and a bad value
// is reported with the file, line, component and parameter. Values never change while the
// component is configured, so update() reads them freely (value() does not allocate).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace singularis::framework {

enum class ParameterKind { kDouble, kInt, kBool, kString, kEnum };
const char* toString(ParameterKind kind);  // "double", "int", "bool", "string", "enum"

// What a parameter means to the tools that run a deployment, declared with the parameter so that
// no tool needs to know a component's type or parameter names (parametersWithRole() in
// parameter_override.hpp finds them).
enum class ParameterRole {
  kNone,
  // A string parameter: the file in which the component writes the run's result (a JSON document)
  // when the run ends; empty: nowhere. `singularis deploy --metrics FILE` sets it, on whichever
  // component declares it (at most one per deployment).
  kResultFile,
};
const char* toString(ParameterRole role);  // "none", "result file"

// Thrown by Component::checkParameters() (or a hook) about one parameter: what() is
// "parameter 'NAME': MESSAGE"; the validator reports MESSAGE at that parameter's <param>.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string parameter, std::string message)
      : std::invalid_argument("parameter '" + parameter + "': " + message),
        parameter_(std::move(parameter)),
        message_(std::move(message)) {}
  const std::string& parameter() const noexcept { return parameter_; }
  const std::string& message() const noexcept { return message_; }

 private:
  std::string parameter_, message_;
};

// An inclusive (or exclusive) interval for a double or int parameter; either end may be open.
template <class T>
struct Range {
  std::optional<T> min, max;
  bool min_exclusive = false;
  bool max_exclusive = false;

  static Range between(T lo, T hi) { return Range{lo, hi}; }
  static Range atLeast(T lo) { return Range{lo, std::nullopt}; }
  static Range atMost(T hi) { return Range{std::nullopt, hi}; }
  static Range above(T lo) { return Range{lo, std::nullopt, true, false}; }  // lo excluded
};

class ParameterBase {
 public:
  virtual ~ParameterBase() = default;
  ParameterBase(const ParameterBase&) = delete;
  ParameterBase& operator=(const ParameterBase&) = delete;

  const std::string& name() const { return name_; }
  const std::string& description() const { return description_; }
  ParameterKind kind() const { return kind_; }
  ParameterRole role() const { return role_; }
  // No default: the deployment must set it.
  bool required() const { return required_; }
  // Set by the deployment (not left at its default).
  bool isSet() const { return set_; }
  // Deployment-wide (Component::declareDeploymentWide): a <param> under <deployment> sets it for
  // every component that declares it, and every component's value must agree.
  bool deploymentWide() const { return deployment_wide_; }
  // The default as text ("" for a required parameter), the accepted values in words
  // ("[0, 10]", "> 0", "one of osc|dls|paper", "true|false", "any text") and the current value.
  std::string defaultText() const { return default_text_; }
  virtual std::string constraintText() const = 0;
  virtual std::string valueText() const = 0;
  // Choices of an enum parameter (empty for the other kinds).
  virtual std::vector<std::string> choices() const { return {}; }

  // Parses and checks `text`; on success stores it and returns true, else leaves the value
  // unchanged and says why in `error` ("'1o0' is not a number", "12 is out of range [0, 10]").
  bool set(std::string_view text, std::string& error);
  // Back to the default (and not set).
  void reset();

 protected:
  ParameterBase() = default;
  virtual bool parse(std::string_view text, std::string& error) = 0;
  virtual void restoreDefault() = 0;

 private:
  friend class Component;
  std::string name_, description_, default_text_;
  ParameterKind kind_ = ParameterKind::kString;
  ParameterRole role_ = ParameterRole::kNone;
  bool required_ = false;
  bool set_ = false;
  bool deployment_wide_ = false;
};

// A parameter of type T: double, int, bool or std::string.
template <class T>
class Parameter final : public ParameterBase {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, int> || std::is_same_v<T, bool> ||
                    std::is_same_v<T, std::string>,
                "Parameter<T>: T must be double, int, bool or std::string");

 public:
  Parameter() = default;
  const T& value() const noexcept { return value_; }
  const T& operator*() const noexcept { return value_; }
  const T* operator->() const noexcept { return &value_; }

  std::string constraintText() const override;
  std::string valueText() const override;
  // The accepted interval (double and int; open for bool and string).
  const Range<T>& range() const noexcept { return range_; }

 private:
  friend class Component;
  bool parse(std::string_view text, std::string& error) override;
  void restoreDefault() override { value_ = default_; }

  T value_{};
  T default_{};
  Range<T> range_{};  // unused for bool and string
};

// One of a fixed set of names (a control law, a detector kind...).
class EnumParameter final : public ParameterBase {
 public:
  EnumParameter() = default;
  const std::string& value() const noexcept { return choices_[static_cast<std::size_t>(index_)]; }
  // Position of the value in the declared choices.
  int index() const noexcept { return index_; }

  std::string constraintText() const override;
  std::string valueText() const override { return value(); }
  std::vector<std::string> choices() const override { return choices_; }

 private:
  friend class Component;
  bool parse(std::string_view text, std::string& error) override;
  void restoreDefault() override { index_ = default_index_; }

  std::vector<std::string> choices_{""};
  int index_ = 0;
  int default_index_ = 0;
};

}  // namespace singularis::framework
