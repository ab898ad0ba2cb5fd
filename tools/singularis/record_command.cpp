// singularis record: records DDS topics of a running deployment to an MCAP file, until SIGINT or
// SIGTERM; then completes the file and prints per-topic counts. `--recover FILE` rewrites a
// file cut short (a recorder killed with SIGKILL) into a complete one with a summary.
//
// With --deployment, a recorder of a realtime deployment whose processes ask for a real-time
// priority runs one priority below the lowest of them (framework::observerScheduling).
//
// It records every topic (or those of --topics), each with its type as an omgidl schema: the
// framework's own types, those of the deployment's <plugin> libraries (--deployment), those of
// every --plugin LIB (repeatable: a name found on SINGULARIS_PLUGIN_PATH and beside the framework
// library, or a path to the .so), and, with no flag, the types the deployments advertise on
// singularis/types (record::TypeCatalog). A topic whose type cannot be learned is recorded raw
// (a schemaless channel) with a warning, and the exit status is 1. An existing output file is
// refused unless --overwrite.
#include "args.hpp"
#include "output_path.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "plugins.hpp"
#include "recording.hpp"
#include "robot_channels.hpp"

#include "singularis/framework/atomic_file.hpp"
#include "singularis/mcap/reader.hpp"
#include "singularis/mcap/recover.hpp"
#include "singularis/mcap/types.hpp"
#include "singularis/record/recorder.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/scheduling.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

namespace singularis::cli {
namespace {


}  // namespace

record::TopicFilter parseTopicFilter(const std::string& list) {
  record::TopicFilter f;
  f.all = false;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw UsageError("--topics: empty topic name in '" + list + "'");
    if (item.find_first_of("*?[") != std::string::npos)
      f.patterns.push_back(item);
    else
      f.names.push_back(item);
  }
  if (f.names.empty() && f.patterns.empty()) throw UsageError("--topics: expected NAME[,NAME...] (globs allowed)");
  return f;
}

int runRecordCommand(int argc, char** argv) {
  // -o FILE is the usual spelling (rosbag2, ros2 bag record -o): the table's short alias of --output.
  const Args args(argc, argv, 2, verbSpec("record"));
  const std::vector<std::string> plugins = args.getAll("plugin");
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");

  if (args.has("recover")) {
    // The file is rewritten in place: every option of a recording conflicts with it.
    for (const OptionSpec& opt : verbSpec("record").options)
      if (opt.name != "recover" && args.has(opt.name))
        throw UsageError("--recover FILE rewrites FILE in place and takes no other option (got --" + opt.name + ")");
    const std::string path = args.get("recover");
    // A recording is a regular file: a device, a FIFO or a directory is neither read nor replaced.
    if (const std::string kind = framework::nonRegularKind(path); !kind.empty())
      throw UsageError("--recover '" + path + "': is " + kind + ", not a recording");
    if (!std::filesystem::exists(path)) throw UsageError("--recover '" + path + "': no such file");
    // The rewrite goes to a temporary file beside it (committed by rename only when complete).
    framework::AtomicOutputFile out(path, "--recover");
    const mcap::RecoverResult r = mcap::recover(path, out.temporaryPath());
    out.commit();
    std::cout << path << ": " << (r.input_complete ? "was complete; " : "cut at byte " + std::to_string(r.cut_offset) +
                                                                            " (" + r.stop_reason + "); ")
              << "rewritten with a summary: " << r.messages << " messages in " << r.chunks_written << " chunks, "
              << r.channels << " channels, " << r.schemas << " schemas\n";
    for (const mcap::Problem& p : r.problems) std::cout << "  offset " << p.offset << ": " << p.what << "\n";
    return 0;
  }

  record::RecorderOptions o;
  if (!args.has("output")) throw UsageError("expected -o FILE (the MCAP file to write)");
  o.output = args.get("output");
  checkOutputPath("-o", o.output, args.has("overwrite"));
  checkOutputOptions(args, {"output", "ready-file"});
  const std::optional<int> domain = domainOption(args);
  if (domain) o.domain = *domain;
  if (args.has("topics") && args.has("all")) throw UsageError("--topics and --all exclude each other");
  if (args.has("topics")) o.filter = parseTopicFilter(args.get("topics"));
  if (args.has("compression")) {
    const std::string c = parseChoice(args.get("compression"), {"zstd", "lz4", "none"}, "compression");
    o.compression = c == "zstd" ? mcap::Compression::Zstd : c == "lz4" ? mcap::Compression::Lz4 : mcap::Compression::None;
  }
  if (args.has("log-time") && parseChoice(args.get("log-time"), {"receive", "sim"}, "log-time") == "sim") {
    if (!args.has("deployment"))
      throw UsageError("--log-time sim needs --deployment FILE.xml (a lockstep deployment: its samples' stamps are "
                       "simulated time)");
    // A whole second: the timeline then reads as simulated time after the start of the recording.
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    o.log_time = record::LogTime::kSim;
    o.log_time_epoch = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::seconds>(now).count()) *
                       1000000000ULL;
  }
  if (args.has("chunk-size")) {
    o.chunk_size = static_cast<std::size_t>(parseInteger(args.get("chunk-size"), "chunk-size", 1, 1024 * 1024, "KiB")) * 1024;
  }
  // The type catalog: the framework's types, the --plugin libraries', the deployment's plugins'.
  framework::ComponentRegistry registry;
  loadPlugins(registry, plugins);
  if (args.has("deployment")) {
    // Subscribe to the deployment's topics before it starts, and describe it in the file.
    const DeploymentTopics dt = deploymentTopics(
        args.get("deployment"), domain, registry);
    o.known = dt.topics;
    o.metadata.push_back(dt.metadata);
    if (o.log_time == record::LogTime::kSim && dt.metadata.metadata.at("time_mode") != "lockstep")
      throw UsageError("--log-time sim: deployment '" + dt.deployment.name + "' runs in realtime mode, where a "
                       "sample's stamp is wall-clock time; record it with --log-time receive");
    addRobotChannels(o, dt.urdf, dt.joint_state_topic);
    o.domain = dt.domain;
    o.participant_properties = toolSecurity(args, "recorder", &dt.deployment);
    // A realtime deployment's samples are taken from its writers' data-sharing pools: a recorder
    // preempted by normal-priority work loses them. Before the recorder's DDS entities exist (its
    // middleware threads inherit it): one priority below the deployment, which it never delays.
    if (dt.scheduling) {
      const std::string problems = framework::applyProcessScheduling(*dt.scheduling);
      if (!problems.empty())
        std::cerr << "singularis record: warning: the machine refused the scheduling '"
                  << framework::describeScheduling(*dt.scheduling) << "' (one below the deployment's): " << problems
                  << " (recording without it)\n";
    }
  }
  if (!args.has("deployment")) o.participant_properties = toolSecurity(args, "recorder");
  for (const framework::TopicType* t : registry.topicTypes()) o.types.push_back(*t);

  installStopSignals();

  record::Recorder recorder(o);
  recorder.start();
  if (args.has("ready-file")) {
    framework::writeFileAtomically(args.get("ready-file"), "ready\n");
  }
  if (!args.has("quiet"))
    std::cerr << "singularis record: recording " << o.filter.describe() << " on domain " << o.domain << " to "
              << o.output << " (Ctrl-C to stop)\n";
  {
    ProgressLine progress("record", progressWanted(args.has("quiet")), [&recorder](double t) {
      const record::Recorder::Progress p = recorder.progress();
      return std::to_string(static_cast<long long>(t)) + " s, " + std::to_string(p.messages) + " messages (" +
             std::to_string(p.bytes / 1024) + " KiB), " + std::to_string(p.lost) + " lost";
    });
    while (!stopRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  recorder.stop();
  const auto counts = recorder.counts();
  std::uint64_t lost = 0, messages = 0;
  for (const auto& c : counts) {
    lost += c.lost;
    messages += c.messages;
  }
  std::cout << record::formatCounts(counts) << o.output << ": " << messages << " messages, " << lost << " lost\n";
  for (const std::string& p : recorder.problems()) std::cout << "  " << p << "\n";
  if (const std::string late = record::formatLate(counts); !late.empty())
    std::cerr << "singularis record: warning: " << late << "\n";
  const std::vector<std::string> raw = recorder.rawTopics();
  if (!raw.empty()) {
    std::string list;
    for (const std::string& t : raw) list += (list.empty() ? "" : ", ") + t;
    std::cerr << "singularis record: " << raw.size() << " topic" << (raw.size() == 1 ? "" : "s")
              << " recorded without a schema (type not learned): " << list
              << "; give the plugin that defines the type (--plugin LIB) to record it decodable\n";
    return 1;
  }
  return 0;
}

}  // namespace singularis::cli
