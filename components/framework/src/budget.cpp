#include "singularis/framework/budget.hpp"

#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

namespace singularis::framework {
namespace {

}  // namespace

const std::vector<std::string>& runtimeCounterNames() {
  static const std::vector<std::string> names = {"cycles",        "missed_cycles",  "deadline_misses",
                                                 "update_errors", "write_failures", "samples_overwritten",
                                                 "foreign_samples"};
  return names;
}

namespace {

// The component's counters, then the runtime's own figures of every component.
std::vector<std::pair<std::string, double>> countersOf(const ComponentReport& r) {
  std::vector<std::pair<std::string, double>> v = r.counters;
  for (const auto& [name, value] :
       {std::pair<const char*, std::uint64_t>{"cycles", r.cycles}, {"missed_cycles", r.missed_cycles},
        {"deadline_misses", r.deadline_misses}, {"update_errors", r.update_errors},
        {"write_failures", r.write_failures}, {"samples_overwritten", r.samples_overwritten},
        {"foreign_samples", r.foreign_samples}}) {
    bool own = false;
    for (const auto& kv : r.counters) own = own || kv.first == name;
    if (!own) v.emplace_back(name, static_cast<double>(value));
  }
  return v;
}

std::optional<double> findCounter(const std::vector<std::pair<std::string, double>>& counters,
                                  const std::string& name) {
  for (const auto& [k, v] : counters)
    if (k == name) return v;
  return std::nullopt;
}

// Counts in full, ratios to 4 digits.
std::string number(double v) {
  std::ostringstream s;
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    s << static_cast<long long>(v);
  else
    s << std::setprecision(4) << v;
  return s.str();
}

std::string counterNames(const std::vector<std::pair<std::string, double>>& counters) {
  std::string t;
  for (const auto& kv : counters) t += (t.empty() ? "" : ", ") + kv.first;
  return t;
}

BudgetCheck check(const BudgetSpec& b, const ComponentReport& r) {
  BudgetCheck c;
  c.budget = &b;
  c.checked = true;
  const std::string head = b.where.str() + ": budget of component '" + b.component + "': ";
  const std::vector<std::pair<std::string, double>> counters = countersOf(r);
  const std::optional<double> num = findCounter(counters, b.counter);
  const std::optional<double> den = b.per.empty() ? std::optional<double>(1.0) : findCounter(counters, b.per);
  for (const auto& [name, found] : {std::pair{b.counter, num.has_value()}, std::pair{b.per, den.has_value()}})
    if (!found) {
      c.exceeded = true;
      c.message = head + "it reports no counter '" + name + "' (its counters: " + counterNames(counters) + ")";
      return c;
    }
  const double n = num.value_or(0.0), d = den.value_or(1.0);
  c.value = d > 0.0 ? n / d : (n > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
  c.exceeded = !(c.value <= b.max);
  const std::string what = b.counter + (b.per.empty() ? "" : " / " + b.per);
  c.message = head + what + " = " + number(c.value) + (c.exceeded ? ", exceeds max " : ", within max ") + number(b.max);
  if (!b.per.empty()) c.message += " (" + number(n) + " of " + number(d) + ")";
  return c;
}

}  // namespace

std::vector<BudgetCheck> checkBudgets(const Deployment& deployment, const std::vector<ComponentReport>& report) {
  std::vector<BudgetCheck> checks;
  for (const BudgetSpec& b : deployment.budgets) {
    const ComponentReport* r = nullptr;
    for (const ComponentReport& x : report)
      if (x.name == b.component) r = &x;
    if (r == nullptr) {
      BudgetCheck c;
      c.budget = &b;
      c.message = b.where.str() + ": budget of component '" + b.component +
                  "': not checked (not in the report: it runs in another process, or its process did not report)";
      checks.push_back(c);
      continue;
    }
    checks.push_back(check(b, *r));
  }
  return checks;
}

bool anyExceeded(const std::vector<BudgetCheck>& checks) {
  for (const BudgetCheck& c : checks)
    if (c.checked && c.exceeded) return true;
  return false;
}

}  // namespace singularis::framework
