// singularis replay FILE: republishes recorded topics with their original timing, at a rate
// factor, or as fast as possible, once or in a loop (--loop, until Ctrl-C), so that components
// can be re-run on recorded data. It plays whether readers are there or not (as ros2 bag play);
// --wait-for-readers N waits (up to --wait-timeout S, default 10) until each topic has N.
#include "args.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "recording.hpp"

#include "singularis/record/replayer.hpp"

#include <atomic>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <optional>

namespace singularis::cli {
namespace {
}  // namespace

int runReplayCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("replay"));
  if (args.positional().size() != 1)
    throw UsageError("expected one recording: singularis replay FILE.mcap [--topics A,B] [--rate R|--fast] [--domain N]");
  record::ReplayOptions o;
  o.input = args.positional().front();
  o.domain = domainOption(args).value_or(0);
  o.participant_properties = toolSecurity(args, "replayer");
  if (args.has("topics")) o.filter = parseTopicFilter(args.get("topics"));
  if (args.has("rate") && args.has("fast")) throw UsageError("--rate and --fast exclude each other");
  if (args.has("rate")) {
    o.rate = parseNumberIn(args.get("rate"), "rate", 0.0, 1000.0, "a speed factor (2: twice as fast)", true);
  }
  if (args.has("fast")) o.rate = 0.0;
  if (args.has("wait-for-readers"))
    o.wait_readers = static_cast<int>(parseInteger(args.get("wait-for-readers"), "wait-for-readers", 0, 1000, "a count of readers"));
  if (args.has("wait-timeout")) {
    if (!args.has("wait-for-readers")) throw UsageError("--wait-timeout is an option of --wait-for-readers N");
    o.wait_timeout = parseNumberIn(args.get("wait-timeout"), "wait-timeout", 0.0, 3600.0, "seconds", true);
  }
  o.loop = args.has("loop");
  installStopSignals();
  std::atomic<std::uint64_t> sent{0};
  o.sent = &sent;
  std::optional<record::ReplayResult> result;
  {
    ProgressLine progress("replay", progressWanted(args.has("quiet")), [&sent](double t) {
      return std::to_string(static_cast<long long>(t)) + " s, " + std::to_string(sent.load()) + " messages sent";
    });
    result = record::replay(o, &stopRequested());
  }
  const record::ReplayResult& r = *result;
  std::uint64_t n = 0;
  for (const auto& c : r.sent) {
    std::cout << std::left << std::setw(28) << c.topic << std::right << std::setw(10) << c.messages << " messages\n";
    n += c.messages;
  }
  std::cout << o.input << ": " << n << " messages replayed in " << std::fixed << std::setprecision(3) << r.wall_seconds
            << " s (recorded over " << r.recorded_seconds << " s)";
  if (o.loop) std::cout << ", " << r.passes << " pass" << (r.passes == 1 ? "" : "es");
  std::cout << "\n";
  return 0;
}

}  // namespace singularis::cli
