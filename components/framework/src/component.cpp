#include "singularis/framework/data_paths.hpp"
#include "singularis/framework/component.hpp"

#include <cctype>
#include <stdexcept>

namespace singularis::framework {

const char* toString(UpdateCode code) {
  switch (code) {
    case UpdateCode::kOk:
      return "ok";
    case UpdateCode::kSkipped:
      return "skipped";
    case UpdateCode::kError:
      return "error";
    case UpdateCode::kFinished:
      return "finished";
  }
  return "?";
}

const char* toString(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnconfigured:
      return "unconfigured";
    case LifecycleState::kInactive:
      return "inactive";
    case LifecycleState::kActive:
      return "active";
    case LifecycleState::kFinished:
      return "finished";
    case LifecycleState::kError:
      return "error";
  }
  return "?";
}

const char* toString(TimeMode mode) { return mode == TimeMode::kLockstep ? "lockstep" : "realtime"; }

const char* toString(SafetyLimits::Monitor m) {
  return m == SafetyLimits::Monitor::kOn ? "on" : m == SafetyLimits::Monitor::kReport ? "report" : "off";
}

const char* toString(PortDirection direction) { return direction == PortDirection::kInput ? "input" : "output"; }

bool isIdentifier(std::string_view name) {
  if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string ComponentContext::resolvePath(const std::string& path) const {
  if (path.empty() || path[0] == '/' || base_dir.empty()) return path;
  return resolveDataPath(base_dir, path);  // beside the deployment, else the installation's (data_paths.hpp)
}

PortBase* Component::findPort(std::string_view name) const noexcept {
  for (PortBase* p : ports_)
    if (p->name() == name) return p;
  return nullptr;
}

ParameterBase* Component::findParameter(std::string_view name) const noexcept {
  for (ParameterBase* p : parameters_)
    if (p->name() == name) return p;
  return nullptr;
}

void Component::declareCounter(std::string name, std::string description) {
  if (!isIdentifier(name)) throw std::logic_error("declareCounter: '" + name + "' is not an identifier");
  for (const CounterSpec& c : counters_)
    if (c.name == name) throw std::logic_error("declareCounter: counter '" + name + "' declared twice");
  counters_.push_back({std::move(name), std::move(description)});
}

void Component::addPort(PortBase& port, std::string name, std::string description, PortDirection direction,
                        const TopicType& type, const PortOptions& options) {
  if (!isIdentifier(name)) throw std::logic_error("port name '" + name + "' is not an identifier");
  if (findPort(name) != nullptr) throw std::logic_error("port '" + name + "' declared twice");
  if (options.depth < 0) throw std::logic_error("port '" + name + "': negative depth");
  port.name_ = std::move(name);
  port.description_ = std::move(description);
  port.direction_ = direction;
  port.type_ = &type;
  port.options_ = options;
  port.clock_ = &cycle_;
  ports_.push_back(&port);
}

bool OutputBase::publish(void* sample) noexcept {
  if (writer_ == nullptr) return true;
  if (writer_->write(sample)) {
    writes_.store(writes_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    return true;
  }
  failures_.store(failures_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  return false;
}

}  // namespace singularis::framework
