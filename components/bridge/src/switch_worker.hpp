// The bridge's clientPublish switches (private to components/bridge): a client's request is done
// by BridgeOptions::switcher on this worker thread (it blocks for up to its timeout + 5 s), never on
// the server thread; the answers are taken back by the server thread, which sends them to the
// clients as status messages. At most kMaxQueued requests wait; more are refused at once.
#pragma once

#include "singularis/bridge/bridge.hpp"
#include "singularis/websocket/server.hpp"

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace singularis::bridge::detail {

class SwitchWorker {
 public:
  static constexpr std::size_t kMaxQueued = 4;
  SwitchWorker(std::function<SwitchAnswer(const SwitchAsk&)> switcher, std::function<void()> wake);
  ~SwitchWorker();
  SwitchWorker(const SwitchWorker&) = delete;
  SwitchWorker& operator=(const SwitchWorker&) = delete;
  // False when kMaxQueued requests already wait.
  bool submit(websocket::ClientId client, SwitchAsk ask);
  std::vector<std::pair<websocket::ClientId, SwitchAnswer>> takeAnswers();
  std::uint64_t asked() const;  // requests done so far

 private:
  void loop();
  std::function<SwitchAnswer(const SwitchAsk&)> switcher_;
  std::function<void()> wake_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::uint64_t asked_ = 0;
  std::deque<std::pair<websocket::ClientId, SwitchAsk>> queue_;
  std::vector<std::pair<websocket::ClientId, SwitchAnswer>> answers_;
  std::thread thread_;
};

}  // namespace singularis::bridge::detail
