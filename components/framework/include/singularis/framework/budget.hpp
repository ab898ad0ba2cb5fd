// Budgets: limits a deployment states on its components' counters (Component::counters(), in the
// final report), so that a run that was overloaded does not end as if it were healthy.
//
//   <budget component="plant" counter="commands_missing" per="steps" max="0.02"/>
//
// holds when the counter, divided by the same component's counter `per` (if given), is at most
// `max`. A counter is one of the component's counters(), or one of the runtime's own figures of
// every component: cycles, missed_cycles, deadline_misses, update_errors, write_failures,
// samples_overwritten (the component's own counter of that name, if any, comes first). singularis deploy checks every budget against the merged report of all processes (with
// --process, those of its own process), prints one line per budget with the measured value and
// the limit, and exits with kBudgetExceededExit when a budget is exceeded and nothing failed.
#pragma once

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/runtime.hpp"

#include <string>
#include <vector>

namespace singularis::framework {

// The exit status of singularis deploy when the run ended cleanly but exceeded a budget.
inline constexpr int kBudgetExceededExit = 3;

struct BudgetCheck {
  const BudgetSpec* budget = nullptr;
  bool checked = false;   // its component is in the report (else another process runs it)
  bool exceeded = false;  // over `max`, or the component has no such counter
  double value = 0.0;     // counter, or counter / per (0 / 0 is 0)
  // "FILE:L:C: budget of component 'plant': commands_missing / steps = 0.034, exceeds max 0.02"
  std::string message;
};

// One check per budget of `deployment`, in file order.
std::vector<BudgetCheck> checkBudgets(const Deployment& deployment, const std::vector<ComponentReport>& report);

// The runtime's own figures of every component, which any budget may name.
const std::vector<std::string>& runtimeCounterNames();

// Whether any checked budget is exceeded.
bool anyExceeded(const std::vector<BudgetCheck>& checks);

}  // namespace singularis::framework
