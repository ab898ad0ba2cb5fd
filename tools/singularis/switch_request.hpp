// The one path by which a Singularis tool asks a running deployment for a controller switch:
// `singularis switch --activate` and the bridge's clientPublish (bridge_command.cpp) both call
// requestSwitch, so that both go through the same service client (framework::SwitchClient: its
// participant name, its DDS Security identity) and meet the same rules of the deployment's switch
// service (who may ask, what may be switched).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace singularis::cli {

struct SwitchCall {
  int domain = 0;
  std::vector<std::pair<std::string, std::string>> security;  // the client's DDS Security (toolSecurity)
  std::vector<std::string> activate, deactivate;              // component names (validated here)
  bool best_effort = false;
  double timeout = 2.0;     // s, (0, 3600]
  std::string deployment;   // the deployment asked; empty: whichever runs on the domain
  std::string client;       // the client's name in the request ("singularis-switch-PID")
};

struct SwitchResult {
  bool answered = false;  // a deployment replied
  bool done = false;      // the whole request was done
  std::string out;        // what `singularis switch` prints on stdout ("switched ...", with its newline)
  std::string err;        // and on stderr (why not), with its newline
};

// Throws UsageError for names or a timeout that the request cannot carry.
SwitchResult requestSwitch(const SwitchCall& call);

}  // namespace singularis::cli
