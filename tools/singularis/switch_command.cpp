// singularis switch: asks a running deployment to switch controllers, over DDS, or to load one.
//
//   singularis switch --activate NAME [--deactivate NAME] [--strict|--best-effort] [--timeout S]
//                     [--domain N] [--deployment NAME]
//   singularis switch --list --deployment FILE.xml [...]   (= singularis list-controllers)
//   singularis switch --load FILE.xml --process NAME [--library LIB] [--timeout S] [--domain N]
//                     [--deployment NAME]
//
// The client joins as DDS participant 'singularis/operator' (--participant NAME: another name): a
// deployment answers only its own processes and the operators it declares (<operator
// participant="singularis/operator"/>; load="true" to allow --load), and refuses the others with
// a reason ("refused: not an operator of deployment ...").
//
// --load writes one LoadRequest on singularis/switch/load with the <component> fragment of
// FILE.xml (state="inactive", group="..."): the process validates it against the running
// deployment, instantiates, configures and connects it, inactive in its switch group, and replies
// on singularis/switch/load_reply; --activate NAME then switches to it. --library LIB (a name, or
// a path, made absolute here if it exists here) is accepted by the process only if, after
// realpath on its host, it is one of the deployment's <plugin> files or lies directly in one of
// its <plugin_dir> directories; anything else is refused unopened, and a file without the
// Singularis note (not built with SINGULARIS_PLUGIN) is refused before it is loaded. Exit status
// 0 when loaded, 1 when refused (the reason is printed) or no reply came, 2 for a bad command line.
//
// Writes one SwitchRequest on singularis/switch/request (idl/ControllerSwitch.idl) and waits for
// the SwitchReply with its request id on singularis/switch/reply: any DDS application can do the
// same. NAME may be a comma-separated list (one member per switch group). Exit status: 0 when the
// switch was done; 1 when it was refused (the reason is printed), no deployment answered, or the
// reply did not come in time; 2 for a bad command line.
#include "args.hpp"
#include "commands.hpp"
#include "switch_request.hpp"

#include "singularis/framework/runtime.hpp"
#include "singularis/framework/service_client.hpp"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace singularis::cli {
namespace {
namespace msg = singularis::msg;

std::vector<std::string> splitNames(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty() || name.size() > msg::NAME_LENGTH)
      throw UsageError("--" + option + ": expected component names separated by commas, got '" + text + "'");
    out.push_back(name);
  }
  if (out.empty() || out.size() > msg::MAX_SWITCH_NAMES)
    throw UsageError("--" + option + ": expected 1 to " + std::to_string(msg::MAX_SWITCH_NAMES) + " names");
  return out;
}

using framework::askUntilAnswered;
using framework::LoadClient;
using framework::SwitchClient;

int parseDomainOption(const Args& args) { return domainOption(args).value_or(0); }

double parseTimeoutOption(const Args& args, double fallback) {
  if (!args.has("timeout")) return fallback;
  return parseNumberIn(args.get("timeout"), "timeout", 0.0, 3600.0, "seconds", true);
}

// The part of a switch and a load request that is the same: --timeout (default `fallback_timeout`),
// --domain, --deployment, this client's name and a fresh request id; then finds the service and
// sends the request until its reply comes. Says why on stderr and returns nothing when no
// deployment answers or no reply comes.
template <class Client, class Request>
auto ask(const Args& args, Request& request, double fallback_timeout, const char* request_topic,
         const char* reply_topic) -> decltype(std::declval<Client&>().reply(0, std::string(), 0.0)) {
  const double timeout = parseTimeoutOption(args, fallback_timeout);
  request.timeout(timeout);
  const int domain = parseDomainOption(args);
  if (args.has("deployment")) {
    if (args.get("deployment").size() > msg::NAME_LENGTH) throw UsageError("--deployment: name too long");
    request.deployment(args.get("deployment").c_str());
  }
  const std::string client = "singularis-switch-" + std::to_string(getpid());
  const std::uint64_t id = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  request.client(client.c_str());
  request.request_id(id);
  // The participant's name: what the deployment's <operator participant="..."> must declare.
  const std::string participant = args.getOr("participant", framework::kOperatorParticipantName);
  if (participant.empty() || participant.size() > 255 ||
      std::any_of(participant.begin(), participant.end(), [](char c) { return c < 0x20 || c > 0x7e; }))
    throw UsageError("--participant: expected a participant name of 1 to 255 printable characters");
  Client dds(domain, request_topic, reply_topic, toolSecurity(args, "operator"), participant);
  if (!dds.waitForService(10.0)) {
    std::cerr << "singularis switch: no deployment with a switch group answers on domain " << domain
              << " (is it running? on this domain?)\n";
    return std::nullopt;
  }
  auto reply = askUntilAnswered(dds, request, id, client, timeout);
  if (!reply) std::cerr << "singularis switch: no reply within " << timeout + 5.0 << " s\n";
  return reply;
}

// singularis switch --load FILE.xml --process NAME [--library LIB] [--timeout S] [--domain N] [--deployment NAME]
int runLoad(const Args& args) {
  for (const char* o : {"activate", "deactivate", "strict", "best-effort"})
    if (args.has(o)) throw UsageError(std::string("--load cannot be combined with --") + o + " (load, then switch)");
  if (!args.has("process")) throw UsageError("--load needs --process NAME (the process to load the component into)");
  const std::string file = args.get("load");
  // Checked before it is opened: a device (/dev/zero), a FIFO or a directory is refused, and a
  // file larger than a fragment can be is not read (the request carries at most
  // MAX_FRAGMENT_LENGTH characters; its file may add an XML declaration).
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw UsageError("--load: no such file '" + file + "'");
  if (!std::filesystem::is_regular_file(file, ec))
    throw UsageError("--load: '" + file + "' is not a regular file (a fragment file was expected)");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec || size > std::uintmax_t{msg::MAX_FRAGMENT_LENGTH} + 4096)
    throw UsageError("--load: '" + file + "' has " + std::to_string(size) + " bytes, more than a fragment may have (" +
                     std::to_string(msg::MAX_FRAGMENT_LENGTH) + " characters)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UsageError("--load: cannot read '" + file + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string fragment = ss.str();
  // An XML declaration of the fragment's file is not part of the fragment.
  // (Its line is kept, so that the reasons' fragment line numbers are the file's.)
  if (fragment.compare(0, 5, "<?xml") == 0 && fragment.find("?>") != std::string::npos)
    fragment.erase(0, fragment.find("?>") + 2);
  if (fragment.find("<component") == std::string::npos)
    throw UsageError("--load: '" + file + "' holds no <component> element");
  if (fragment.size() > msg::MAX_FRAGMENT_LENGTH)
    throw UsageError("--load: the fragment has " + std::to_string(fragment.size()) + " characters, at most " +
                     std::to_string(msg::MAX_FRAGMENT_LENGTH));
  msg::LoadRequest request;
  request.fragment(fragment.c_str());
  if (args.get("process").size() > msg::NAME_LENGTH) throw UsageError("--process: name too long");
  request.process(args.get("process").c_str());
  if (args.has("library")) {
    // A library that exists here is named by its absolute path (the deployment resolves the rest).
    std::string lib = args.get("library");
    char buf[PATH_MAX];
    if (lib.find('/') != std::string::npos && ::realpath(lib.c_str(), buf) != nullptr) lib = buf;
    if (lib.size() > msg::MAX_LIBRARY_LENGTH) throw UsageError("--library: path too long");
    request.library(lib.c_str());
  }
  const auto reply = ask<LoadClient>(args, request, 5.0, framework::kLoadRequestTopic, framework::kLoadReplyTopic);
  if (!reply) return 1;
  const std::string where = " (deployment '" + reply->deployment().to_string() + "', process '" +
                            reply->process().to_string() + "')";
  if (!reply->done()) {
    std::cerr << "singularis switch: load refused" << where << ": " << reply->reason().to_string() << "\n";
    return 1;
  }
  std::cout << "loaded '" << reply->component_name().to_string() << "'" << where
            << ", inactive: singularis switch --activate " << reply->component_name().to_string()
            << " switches to it\n";
  return 0;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

int runSwitchCommand(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (std::string(argv[i]) == "--list") return runListControllers(argc, argv, 2);  // controllers_command.cpp
  const Args args(argc, argv, 2, verbSpec("switch"));
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional().front() +
                     "': singularis switch --activate NAME [--deactivate NAME] [--strict|--best-effort] "
                     "[--timeout S] [--domain N] [--deployment NAME] [--keystore DIR [--identity NAME]], or --load FILE.xml "
                     "--process NAME [--library LIB] [--timeout S] [--domain N] (LIB: one of the deployment's <plugin> files, or a "
                     "library directly in one of its <plugin_dir>s)");
  if (args.has("load")) return runLoad(args);
  if (args.has("process") || args.has("library")) throw UsageError("--process and --library go with --load FILE.xml");
  if (!args.has("activate"))
    throw UsageError("--activate NAME is required (the controller to switch to; its switch group's active "
                     "member is deactivated at the same cycle)");
  if (args.has("strict") && args.has("best-effort")) throw UsageError("give --strict or --best-effort, not both");
  SwitchCall call;
  call.activate = splitNames(args.get("activate"), "activate");
  if (args.has("deactivate")) call.deactivate = splitNames(args.get("deactivate"), "deactivate");
  call.best_effort = args.has("best-effort");
  call.timeout = parseTimeoutOption(args, 2.0);
  call.domain = parseDomainOption(args);
  if (args.has("deployment")) call.deployment = args.get("deployment");
  call.client = "singularis-switch-" + std::to_string(getpid());
  call.security = toolSecurity(args, "operator");
  const SwitchResult r = requestSwitch(call);
  std::cout << r.out;
  std::cerr << r.err;
  return r.done ? 0 : 1;
}

SwitchResult requestSwitch(const SwitchCall& call) {
  msg::SwitchRequest request;
  for (const std::string& n : call.activate) request.activate().push_back(n);
  for (const std::string& n : call.deactivate) request.deactivate().push_back(n);
  if (call.activate.empty() || call.activate.size() > msg::MAX_SWITCH_NAMES ||
      call.deactivate.size() > msg::MAX_SWITCH_NAMES)
    throw UsageError("a switch names 1 to " + std::to_string(msg::MAX_SWITCH_NAMES) + " components to activate");
  for (const auto* list : {&call.activate, &call.deactivate})
    for (const std::string& n : *list)
      if (n.empty() || n.size() > msg::NAME_LENGTH)
        throw UsageError("a component name has 1 to " + std::to_string(msg::NAME_LENGTH) + " characters, got '" + n +
                         "'");
  if (!(call.timeout > 0.0) || call.timeout > 3600.0) throw UsageError("--timeout: expected seconds in (0, 3600]");
  if (call.deployment.size() > msg::NAME_LENGTH) throw UsageError("--deployment: name too long");
  request.strictness(call.best_effort ? msg::SWITCH_BEST_EFFORT : msg::SWITCH_STRICT);
  request.timeout(call.timeout);
  if (!call.deployment.empty()) request.deployment(call.deployment.c_str());
  const std::uint64_t id = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  request.client(call.client.c_str());
  request.request_id(id);
  SwitchResult result;
  SwitchClient dds(call.domain, framework::kSwitchRequestTopic, framework::kSwitchReplyTopic, call.security);
  if (!dds.waitForService(10.0)) {
    result.err = "singularis switch: no deployment with a switch group answers on domain " +
                 std::to_string(call.domain) + " (is it running? on this domain?)\n";
    return result;
  }
  const std::optional<msg::SwitchReply> reply = askUntilAnswered(dds, request, id, call.client, call.timeout);
  if (!reply) {
    std::ostringstream o;
    o << "singularis switch: no reply within " << call.timeout + 5.0 << " s\n";
    result.err = o.str();
    return result;
  }
  result.answered = true;
  result.done = reply->done();
  std::vector<std::string> activated, deactivated;
  for (const auto& n : reply->activated()) activated.push_back(n.to_string());
  for (const auto& n : reply->deactivated()) deactivated.push_back(n.to_string());
  const std::string where = " (deployment '" + reply->deployment().to_string() + "', process '" +
                            reply->process().to_string() + "')";
  if (!activated.empty()) {
    std::ostringstream o;
    o.precision(3);
    o << std::fixed << "switched" << where << ": activated " << joined(activated);
    if (!deactivated.empty()) o << ", deactivated " << joined(deactivated);
    o << "; first command of cycle " << reply->effective_cycle() << " (requested at cycle "
      << reply->requested_cycle() << ", " << reply->effective_cycle() - reply->requested_cycle() << " cycles, "
      << reply->latency() * 1e3 << " ms after the request arrived)\n";
    result.out = o.str();
  }
  if (!reply->done())
    result.err = "singularis switch: refused" + (activated.empty() ? where : std::string()) + ": " +
                 reply->reason().to_string() + "\n";
  return result;
}

}  // namespace singularis::cli
