// A client of a deployment's switch service (idl/ControllerSwitch.idl) over DDS: a request is
// sent again every second until its reply comes. Used by the soak test and the realtime benchmark.
#pragma once

#include "service_client.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace switchtest {

namespace msg = singularis::msg;

class SwitchClient {
 public:
  explicit SwitchClient(int domain, std::string name = "soak")
      : name_(std::move(name)),
        dds_(domain, singularis::framework::kSwitchRequestTopic, singularis::framework::kSwitchReplyTopic) {}

  // Until `n` switch services matched both ways (false after `timeout` s).
  bool matched(int n, double timeout = 20.0) { return dds_.matched(n, timeout); }

  // Sends the request and waits for its reply (nothing after `timeout` s).
  std::optional<msg::SwitchReply> ask(const std::vector<std::string>& activate, const std::vector<std::string>& deactivate,
                                      bool strict = true, double timeout = 10.0) {
    msg::SwitchRequest r;
    r.request_id(++id_);
    r.client(name_.c_str());
    for (const auto& a : activate) r.activate().push_back(a);
    for (const auto& a : deactivate) r.deactivate().push_back(a);
    r.strictness(strict ? msg::SWITCH_STRICT : msg::SWITCH_BEST_EFFORT);
    r.timeout(2.0);
    dds_.send(r);
    const auto start = std::chrono::steady_clock::now();
    auto resend = start + std::chrono::seconds(1);
    std::optional<msg::SwitchReply> reply;
    while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(timeout)) {
      if (dds_.takeReplies([&](const msg::SwitchReply& p) {
            if (p.request_id() != id_ || p.client().to_string() != name_) return false;
            reply = p;
            return true;
          }))
        return reply;
      if (std::chrono::steady_clock::now() > resend) {
        dds_.send(r);
        resend += std::chrono::seconds(1);
      }
      dds_.waitForReply(0.001);
    }
    return std::nullopt;
  }

 private:
  std::string name_;
  std::uint64_t id_ = 0;
  testsupport::ServiceClient<msg::SwitchRequest, msg::SwitchRequestPubSubType, msg::SwitchReply,
                             msg::SwitchReplyPubSubType>
      dds_;
};

}  // namespace switchtest
