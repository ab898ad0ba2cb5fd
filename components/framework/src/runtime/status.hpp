// The status publisher: with <status> in the deployment, every component's report as a
// ComponentStatus sample on the status topic, every `period` s from a thread of its own and once
// more at the end (Runtime::stop()).
//
// Threads: create() and start() run on the thread calling Runtime::start(), stop() and the last
// publish() on the one calling stop(); the status thread reads the instances' atomics only. The
// mutex guards the stop flag the status thread sleeps on.
#pragma once

#include "dds_entities.hpp"
#include "operators.hpp"

#include <condition_variable>
#include <mutex>
#include <thread>

namespace singularis::framework::rt {

class StatusPublisher {
 public:
  StatusPublisher(const ProcessContext& ctx, DdsEntities& dds, const InstanceList& instances,
                  const RequestGuard& guard)
      : ctx_(ctx), dds_(dds), instances_(instances), guard_(guard) {}

  // The status writer (nothing without <status>). Throws RuntimeError.
  void create();
  void start();
  void stop();
  // One sample per component, now.
  void publish();
  // Forgets the writer (DdsEntities::close deletes it).
  void release() { writer_ = nullptr; }

 private:
  const ProcessContext& ctx_;
  DdsEntities& dds_;
  const InstanceList& instances_;
  const RequestGuard& guard_;  // the process's refused requests, in every sample
  fdds::DataWriter* writer_ = nullptr;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
};

}  // namespace singularis::framework::rt
