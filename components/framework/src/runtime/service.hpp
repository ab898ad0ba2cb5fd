// The control service of a process whose deployment has switch groups: the switch service
// (SwitchRequest on singularis/switch/request, SwitchReply on /reply) and the load service
// (LoadRequest on singularis/switch/load, LoadReply on /load_reply), on a thread of its own that
// is never a real-time one. Each request is answered by exactly one process (the one hosting what
// it names); the latest replies are kept so that a client that repeats a request (its reply was
// lost) gets the same reply without a second switch. Every process's load replies also tell the
// switch coordinator which components other processes have loaded.
//
// Threads: create() and start() run on the thread calling Runtime::start(), stop() on the one
// calling stop(); everything else on the service thread, which alone touches the readers, writers
// and the recent replies. It calls into the switch coordinator and the loader, which lock.
#pragma once

#include "dds_entities.hpp"
#include "loader.hpp"
#include "operators.hpp"
#include "singularis/msg/ControllerSwitch.h"
#include "switch_groups.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <atomic>
#include <deque>
#include <thread>

namespace singularis::framework::rt {

class ControlService {
 public:
  ControlService(const ProcessContext& ctx, DdsEntities& dds, SwitchCoordinator& switches, Loader& loader,
                 RequestGuard& guard)
      : ctx_(ctx), dds_(dds), switches_(switches), loader_(loader), guard_(guard) {}

  // The service's readers and writers (nothing without switch groups). Throws RuntimeError.
  void create();
  void start();
  void stop();
  // Forgets the readers and writers (DdsEntities::close deletes them).
  void release();

 private:
  void run();
  void serveSwitch(const msg::SwitchRequest& r, const fdds::SampleInfo& info, std::int64_t arrival_ns);
  void serveLoad(const msg::LoadRequest& r, const fdds::SampleInfo& info);
  // A reply to a refused request, at most kRefusalRepliesPerSecond of them (a flood of requests
  // is counted, not answered one by one).
  bool mayAnswerRefusal();
  static constexpr int kRefusalRepliesPerSecond = 20;
  void learnLoads();

  const ProcessContext& ctx_;
  DdsEntities& dds_;
  SwitchCoordinator& switches_;
  Loader& loader_;
  RequestGuard& guard_;  // who may ask (operators.hpp)
  std::int64_t refusal_window_ns_ = 0;
  int refusal_replies_ = 0;
  fdds::DataReader* switch_reader_ = nullptr;     // SwitchRequest
  fdds::DataWriter* switch_writer_ = nullptr;     // SwitchReply
  fdds::DataReader* load_reader_ = nullptr;       // LoadRequest
  fdds::DataWriter* load_writer_ = nullptr;       // LoadReply
  fdds::DataReader* load_reply_reader_ = nullptr;  // every process's LoadReply: what was loaded elsewhere
  std::thread thread_;
  std::atomic<bool> stop_{false};
  fdds::GuardCondition wake_;
  fdds::WaitSet waitset_;
  bool attached_ = false;
  // The latest replies, by client and request id: a client that got no reply (a reply written
  // before the service's writer had matched the client's reader is lost: the topics are volatile)
  // sends the same request again, and gets the same reply without a second switch.
  std::deque<msg::SwitchReply> recent_replies_;
  std::deque<msg::LoadReply> recent_load_replies_;
};

}  // namespace singularis::framework::rt
