#include "singularis/framework/budget.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace singularis::framework {
namespace {

const double* findCounter(const ComponentReport& r, const std::string& name) {
  for (const auto& [k, v] : r.counters)
    if (k == name) return &v;
  return nullptr;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

std::string counterNames(const ComponentReport& r) {
  std::string t;
  for (const auto& kv : r.counters) t += (t.empty() ? "" : ", ") + kv.first;
  return t.empty() ? "none" : t;
}

BudgetCheck check(const BudgetSpec& b, const ComponentReport& r) {
  BudgetCheck c;
  c.budget = &b;
  c.checked = true;
  const std::string head = b.where.str() + ": budget of component '" + b.component + "': ";
  const double* num = findCounter(r, b.counter);
  const double* den = b.per.empty() ? nullptr : findCounter(r, b.per);
  for (const auto& [name, found] : {std::pair{b.counter, num != nullptr}, std::pair{b.per, b.per.empty() || den}})
    if (!found) {
      c.exceeded = true;
      c.message = head + "it reports no counter '" + name + "' (its counters: " + counterNames(r) + ")";
      return c;
    }
  const std::string what = b.counter + (b.per.empty() ? "" : " / " + b.per);
  if (den == nullptr)
    c.value = *num;
  else if (*den > 0.0)
    c.value = *num / *den;
  else
    c.value = *num > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  c.exceeded = !(c.value <= b.max);
  c.message = head + what + " = " + number(c.value) + (c.exceeded ? ", exceeds max " : ", within max ") + number(b.max);
  if (den != nullptr) c.message += " (" + number(*num) + " of " + number(*den) + ")";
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
      c.message = b.where.str() + ": budget of component '" + b.component + "': not checked here (not in this process)";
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
