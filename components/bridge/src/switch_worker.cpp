#include "switch_worker.hpp"

#include <exception>

namespace singularis::bridge::detail {

SwitchWorker::SwitchWorker(std::function<SwitchAnswer(const SwitchAsk&)> switcher, std::function<void()> wake)
    : switcher_(std::move(switcher)), wake_(std::move(wake)), thread_([this] { loop(); }) {}

SwitchWorker::~SwitchWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

bool SwitchWorker::submit(websocket::ClientId client, SwitchAsk ask) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.size() >= kMaxQueued) return false;
    queue_.emplace_back(client, std::move(ask));
  }
  cv_.notify_one();
  return true;
}

std::vector<std::pair<websocket::ClientId, SwitchAnswer>> SwitchWorker::takeAnswers() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<websocket::ClientId, SwitchAnswer>> out;
  out.swap(answers_);
  return out;
}

std::uint64_t SwitchWorker::asked() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return asked_;
}

void SwitchWorker::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_) return;  // requests still queued are dropped: the bridge is ending
    auto [client, ask] = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    SwitchAnswer a;
    try {
      a = switcher_(ask);
    } catch (const std::exception& e) {
      a.done = false;
      a.message = e.what();
    }
    lock.lock();
    ++asked_;
    answers_.emplace_back(client, std::move(a));
    wake_();
  }
}

}  // namespace singularis::bridge::detail
