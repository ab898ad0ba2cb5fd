// A client of a deployment's switch service (idl/ControllerSwitch.idl) over DDS, on the
// framework's service client (what `singularis switch` uses): numbered requests, each sent again
// until its reply comes; and the two text helpers both use to rewrite the shipped deployment.
// Used by the soak test and the realtime benchmark.
#pragma once

#include "singularis/framework/service_client.hpp"

#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace switchtest {

namespace msg = singularis::msg;

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

class SwitchClient {
 public:
  explicit SwitchClient(int domain, std::string name = "soak")
      : name_(std::move(name)),
        dds_(domain, singularis::framework::kSwitchRequestTopic, singularis::framework::kSwitchReplyTopic) {}

  // Until `n` switch services matched both ways (false after `timeout` s).
  bool matched(int n, double timeout = 20.0) { return dds_.matched(n, timeout); }

  // Sends the request until its reply comes (nothing after `timeout` + 5 s).
  std::optional<msg::SwitchReply> ask(const std::vector<std::string>& activate, const std::vector<std::string>& deactivate,
                                      bool strict = true, double timeout = 5.0) {
    msg::SwitchRequest r;
    r.request_id(++id_);
    r.client(name_.c_str());
    for (const auto& a : activate) r.activate().push_back(a);
    for (const auto& a : deactivate) r.deactivate().push_back(a);
    r.strictness(strict ? msg::SWITCH_STRICT : msg::SWITCH_BEST_EFFORT);
    r.timeout(2.0);
    return singularis::framework::askUntilAnswered(dds_, r, id_, name_, timeout);
  }

 private:
  std::string name_;
  std::uint64_t id_ = 0;
  singularis::framework::SwitchClient dds_;
};

}  // namespace switchtest
