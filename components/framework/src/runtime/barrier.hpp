// The start barrier and supervision of a deployment's other processes (deployments of more than
// one process), on topic singularis/processes (ProcessState, reliable, transient-local, 1 s
// liveliness lease): each process says when all its endpoints have matched (READY, with a proposal
// for the epoch of periodic triggers), waits until every process has, says RUNNING, STOPPING or
// FAILED; wait() learns from it that another process stopped, failed or died.
//
// Threads: create(), arrive() and pollStarting() run on the thread calling Runtime::start();
// publish() on that thread or the one calling stop(); poll() on the thread calling
// Runtime::wait() (one at a time). No lock: the facade never runs these concurrently.
#pragma once

#include "dds_entities.hpp"

#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/common/InstanceHandle.hpp>

#include <map>
#include <optional>
#include <string>

namespace singularis::framework::rt {

class ProcessBarrier {
 public:
  ProcessBarrier(const ProcessContext& ctx, DdsEntities& dds) : ctx_(ctx), dds_(dds) {}

  // The process-state writer and reader (nothing with a single process). Throws RuntimeError.
  void create();
  bool active() const { return writer_ != nullptr; }
  // This process's state (a warning if it cannot be written).
  void publish(std::uint16_t state, std::int64_t epoch, const std::string& reason);
  // A reader that has matched a writer from the writer's side only may still drop its first
  // samples: each process therefore says when all of its own endpoints have matched, and no
  // process activates a component before every process of the deployment has said so. Returns
  // the largest epoch proposed (or a proposal of its own with a single process). Throws
  // RuntimeError on a timeout, another process's failure or a cancelled start.
  std::int64_t arrive(double timeout);
  // While starting: records which processes are ready (and their epoch proposals); throws if
  // another process failed to start, or if the start was cancelled (a signal).
  void pollStarting();
  // Whether another process of the deployment has stopped (kPeerStopped) or failed or died
  // (kPeerFailed) since the last call; `reason` names it.
  std::optional<Runtime::WaitResult> poll(std::string& reason);
  // Forgets the writer and reader (DdsEntities::close deletes them).
  void release() { writer_ = nullptr; reader_ = nullptr; }

 private:
  const ProcessContext& ctx_;
  DdsEntities& dds_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::map<fdds::InstanceHandle_t, std::string> peers_;  // process-state writer -> process name
  std::map<std::string, std::int64_t> ready_;            // processes ready, with their epoch proposal
};

}  // namespace singularis::framework::rt
