// Loading a component into the running process (Runtime::loadComponent, the load service): the
// fragment is validated against the running deployment's text (the deployment file with every
// component loaded since), instantiated, configured, connected and matched, joins its switch group
// inactive and is handed to the executor. The loader owns that text and the deployments the loaded
// components were validated in (each owns its component's spec).
//
// Threads: load() runs off the real-time threads (the switch service's, or a caller of
// loadComponent), one load or switch at a time: it holds the switch coordinator's lock throughout.
// readRunningText() runs on the thread calling start().
#pragma once

#include "dds_entities.hpp"
#include "executor.hpp"
#include "switch_groups.hpp"

#include <deque>
#include <string>

namespace singularis::framework::rt {

class Loader {
 public:
  Loader(const ProcessContext& ctx, InstanceList& instances, DdsEntities& dds, SwitchCoordinator& switches,
         Executor& executor)
      : ctx_(ctx), instances_(instances), dds_(dds), switches_(switches), executor_(executor) {}

  // Reads the deployment file as started (a fragment is validated against it).
  void readRunningText();
  // See Runtime::loadComponent.
  LoadOutcome load(const std::string& fragment, const std::string& library, double match_timeout);

 private:
  const ProcessContext& ctx_;
  InstanceList& instances_;
  DdsEntities& dds_;
  SwitchCoordinator& switches_;
  Executor& executor_;
  std::string running_text_;                   // the deployment file as started, with every component loaded since
  std::deque<Deployment> loaded_deployments_;  // what each loaded component was validated in (owns its spec)
  std::size_t loaded_here_ = 0;
};

}  // namespace singularis::framework::rt
