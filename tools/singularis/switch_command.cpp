// singularis switch: asks a running deployment to switch controllers, over DDS, or to load one.
//
//   singularis switch --activate NAME [--deactivate NAME] [--strict|--best-effort] [--timeout S]
//                     [--domain N] [--deployment NAME]
//   singularis switch --list --deployment FILE.xml [...]   (= singularis list-controllers)
//   singularis switch --load FILE.xml --process NAME [--library LIB] [--timeout S] [--domain N]
//                     [--deployment NAME]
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

int parseDomainOption(const Args& args) {
  if (!args.has("domain")) return 0;
  return parseDomain(args.get("domain"));
}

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
  Client dds(domain, request_topic, reply_topic, toolSecurity(args, "operator"));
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
  msg::SwitchRequest request;
  for (const std::string& n : splitNames(args.get("activate"), "activate")) request.activate().push_back(n);
  if (args.has("deactivate"))
    for (const std::string& n : splitNames(args.get("deactivate"), "deactivate")) request.deactivate().push_back(n);
  request.strictness(args.has("best-effort") ? msg::SWITCH_BEST_EFFORT : msg::SWITCH_STRICT);
  const std::optional<msg::SwitchReply> reply =
      ask<SwitchClient>(args, request, 2.0, framework::kSwitchRequestTopic, framework::kSwitchReplyTopic);
  if (!reply) return 1;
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
    std::cout << o.str();
  }
  if (!reply->done()) {
    std::cerr << "singularis switch: refused" << (activated.empty() ? where : std::string()) << ": "
              << reply->reason().to_string() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace singularis::cli
