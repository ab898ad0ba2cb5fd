// The bridge's per-client state (private to components/bridge): the bounded queue of messages
// waiting for a client's socket, and its subscriptions. Guarded by the bridge's mutex.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace singularis::bridge::detail {

// One queued message: the slot's buffer keeps its capacity when reused.
struct Slot {
  std::uint32_t subscription = 0;
  std::uint32_t channel = 0;
  std::uint64_t log_time = 0;
  std::vector<std::uint8_t> bytes;
};

// A fixed-capacity ring of slots: pushing onto a full ring overwrites (drops) the oldest.
class Ring {
 public:
  explicit Ring(std::size_t capacity) : slots_(capacity) {}
  // The slot to fill; `dropped` tells whether the oldest message was overwritten.
  Slot& push(bool& dropped) {
    dropped = size_ == slots_.size();
    Slot& s = slots_[(head_ + size_) % slots_.size()];
    if (dropped)
      head_ = (head_ + 1) % slots_.size();
    else
      ++size_;
    return s;
  }
  bool empty() const { return size_ == 0; }
  Slot& front() { return slots_[head_]; }
  void pop() {
    head_ = (head_ + 1) % slots_.size();
    --size_;
  }
  // Removes that channel's messages; returns how many.
  std::size_t clearChannel(std::uint32_t channel) {
    // Rare (an unsubscribe): rebuild without that channel's messages.
    std::vector<Slot> kept;
    std::size_t removed = 0;
    while (!empty()) {
      if (front().channel != channel) kept.push_back(std::move(front()));
      else ++removed;
      pop();
    }
    head_ = 0;
    size_ = 0;
    for (Slot& s : kept) {
      bool d;
      std::swap(push(d), s);
    }
    return removed;
  }

 private:
  std::vector<Slot> slots_;
  std::size_t head_ = 0, size_ = 0;
};

struct Client {
  explicit Client(std::size_t depth) : queue(depth) {}
  std::map<std::uint32_t, std::uint32_t> subscription_of;  // channel -> subscription id
  std::map<std::uint32_t, std::uint32_t> channel_of;       // subscription id -> channel
  std::map<std::uint32_t, std::string> published;          // client channel id -> topic (clientPublish)
  // ws://HOST:PORT/?rate=N: at most N messages a second per channel (by reception time), the
  // others not queued; 0: every message.
  std::uint64_t min_interval_ns = 0;
  std::map<std::uint32_t, std::uint64_t> last_queued;       // channel -> reception time, ns
  Ring queue;
};

}  // namespace singularis::bridge::detail
