// singularis analyze FILE.mcap: the metrics of the method (the JSON of singularis sim and deploy
// --metrics, same keys) computed from a recording, and the run as the CSV of singularis sim
// (which tools/plot_figures.py draws). The messages are decoded with the generated types; a cycle
// is the plant's true joint state, the command applied, the reference and the regions of one
// cycle index, as the live `metrics` component sees them (the same code: robot/cycle_sample.hpp).
#include "singularis/framework/atomic_file.hpp"
#include "args.hpp"
#include "output_path.hpp"
#include "commands.hpp"

#include "singularis/control/scenario.hpp"
#include "singularis/mcap/reader.hpp"
#include "singularis/msg/CommandAuditPubSubTypes.h"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"
#include "singularis/msg/JointStatePubSubTypes.h"
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"
#include "singularis/msg/RegionStatePubSubTypes.h"
#include "singularis/msg/TaskReferencePubSubTypes.h"
#include "singularis/robot/cycle_sample.hpp"
#include "singularis/robot/switch_figures.hpp"
#include "singularis/sim/simulation.hpp"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace singularis::cli {
namespace {

template <class T, class PubSub>
bool decode(const mcap::MessageView& v, T& out) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(v.message.data_size));
  std::memcpy(payload.data, v.message.data, v.message.data_size);
  payload.length = static_cast<std::uint32_t>(v.message.data_size);
  PubSub type;
  return type.deserialize(&payload, &out);
}

struct Cycle {
  std::optional<msg::JointState> truth;
  std::optional<msg::JointTorqueCommand> cmd;
  std::optional<msg::TaskReference> ref;
  std::optional<msg::RegionState> regions;
  int commands = 0;
};

void writeAtomically(const std::string& path, const std::string& text) {
  try {
    framework::writeFileAtomically(path, text);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

int runAnalyzeCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("analyze"));
  checkOutputPaths(args, {"json", "csv"});  // before anything runs: an existing file needs --overwrite
  if (args.positional().size() != 1)
    throw UsageError("expected one recording: singularis analyze FILE.mcap [--json OUT] [--csv OUT]");
  const std::string path = args.positional().front();
  checkOutputOptions(args, {"json", "csv"});
  std::error_code ec;
  for (const char* o : {"json", "csv"})
    if (args.has(o) && std::filesystem::equivalent(args.get(o), path, ec))
      throw UsageError(std::string("--") + o + " '" + args.get(o) + "' is the recording itself");
  mcap::Reader reader(path);
  if (!reader.status().stop_reason.empty())
    std::cerr << "singularis analyze: " << path << ": " << reader.status().stop_reason
              << " (analysing what could be read)\n";

  // What was recorded: from the deployment's description in the file, unless given.
  std::string scenario_name = args.getOr("scenario", ""), controller = args.getOr("controller", "");
  for (const mcap::Metadata& m : reader.metadata()) {
    if (m.name != "singularis.deployment") continue;
    if (scenario_name.empty() && m.metadata.count("scenario")) scenario_name = m.metadata.at("scenario");
  }
  if (scenario_name.empty())
    throw UsageError(path + ": the recording does not say which scenario it ran (its deployment names no "
                            "scenario parameter): give --scenario NAME");
  const Scenario sc = loadScenario(scenario_name);
  if (!controller.empty()) controllerConfigFor(controller, sc);  // validates the name

  const std::string truth_topic = args.getOr("truth-topic", "joint_state_truth");
  const std::string cmd_topic = args.getOr("command-topic", "torque");
  const std::string ref_topic = args.getOr("reference-topic", "task_reference");
  const std::string regions_topic = args.getOr("regions-topic", "region_state");
  std::map<std::string, std::uint16_t> channel_of;
  for (const auto& [id, ch] : reader.channels()) channel_of[ch.topic] = id;
  for (const std::string& t : {truth_topic, cmd_topic, ref_topic, regions_topic})
    if (!channel_of.count(t)) {
      std::string all;
      for (const auto& [topic, id] : channel_of) all += (all.empty() ? "" : ", ") + topic;
      throw UsageError(path + ": no topic '" + t + "' in the recording (its topics: " + all + ")");
    }

  // The switch figures, from the plant's audit and the switch replies, as the live metrics do.
  const std::string audit_topic = "command_audit", reply_topic = "singularis/switch/reply";
  const Model model = buildModelFromUrdfFile(sc.urdf);
  const auto run_cycles = static_cast<std::uint64_t>(std::lround(sc.runDuration() / sc.dt));
  robot::SwitchFigures switches;
  switches.configure(run_cycles, model.dof());
  const bool audited = channel_of.count(audit_topic) > 0;

  std::map<std::uint64_t, Cycle> cycles;
  std::uint64_t undecodable = 0;
  reader.for_each_message(
      [&](const mcap::MessageView& v) {
        const std::string& topic = v.channel->topic;
        if (topic == truth_topic) {
          msg::JointState m;
          if (!decode<msg::JointState, msg::JointStatePubSubType>(v, m)) return void(++undecodable);
          cycles[m.stamp().cycle()].truth = m;
        } else if (topic == cmd_topic) {
          msg::JointTorqueCommand m;
          if (!decode<msg::JointTorqueCommand, msg::JointTorqueCommandPubSubType>(v, m)) return void(++undecodable);
          Cycle& c = cycles[m.stamp().cycle()];
          if (!c.cmd) c.cmd = m;
          ++c.commands;
        } else if (topic == ref_topic) {
          msg::TaskReference m;
          if (!decode<msg::TaskReference, msg::TaskReferencePubSubType>(v, m)) return void(++undecodable);
          cycles[m.stamp().cycle()].ref = m;
        } else if (topic == audit_topic) {
          msg::CommandAudit m;
          if (!decode<msg::CommandAudit, msg::CommandAuditPubSubType>(v, m)) return void(++undecodable);
          switches.recordAudit(m);
        } else if (topic == reply_topic) {
          msg::SwitchReply m;
          if (!decode<msg::SwitchReply, msg::SwitchReplyPubSubType>(v, m)) return void(++undecodable);
          switches.recordReply(m);
        } else if (topic == regions_topic) {
          msg::RegionState m;
          if (!decode<msg::RegionState, msg::RegionStatePubSubType>(v, m)) return void(++undecodable);
          cycles[m.stamp().cycle()].regions = m;
        }
      },
      mcap::ReadOrder::File);

  Data data(model);
  const int n = model.dof();
  const int frame = model.frameIndex(sc.frame);
  Matrix6X J = Matrix6X::Zero(6, n);
  std::uint64_t last = 0, complete = 0, two_commands = 0;
  for (const auto& [k, c] : cycles)
    if (k < run_cycles && c.truth && c.cmd && c.ref && c.regions) last = k + 1;
  std::vector<CycleSample> samples(last);
  std::vector<unsigned char> have(last, 0);
  SimResult result;
  result.cycles.resize(last);
  for (std::uint64_t k = 0; k < last; ++k) {
    CycleSample& s = samples[k];
    s.q = VectorX::Zero(n);
    s.qd = VectorX::Zero(n);
    s.tau = VectorX::Zero(n);
    const auto it = cycles.find(k);
    if (it == cycles.end()) continue;
    const Cycle& c = it->second;
    if (!(c.truth && c.cmd && c.ref && c.regions)) continue;
    if (c.commands > 1) ++two_commands;
    if (!robot::fillCycleSample(model, data, frame, sc.offset, static_cast<double>(k) * sc.dt, *c.truth, *c.cmd,
                                *c.ref, *c.regions, J, s))
      throw UsageError(path + ": cycle " + std::to_string(k) + ": messages for " + std::to_string(c.truth->dof()) +
                       " joints, the robot has " + std::to_string(n));
    have[k] = 1;
    ++complete;
    SimCycle& row = result.cycles[k];
    for (int i = 0; i < 6; ++i) row.error[i] = c.cmd->error()[static_cast<std::size_t>(i)];
    row.removed = c.cmd->removed_directions();
    row.blend = c.cmd->blend();
    row.held = c.cmd->held();
    row.replanned = c.ref->replanned();
  }
  if (controller.empty()) {
    // The laws of the recorded commands, in order of first appearance (as the metrics component
    // names them): "paper", or "paper,dls" after a switch.
    std::vector<std::string> laws;
    for (const auto& [k, c] : cycles)
      if (c.cmd) {
        const std::string law = c.cmd->law().c_str();
        if (!law.empty() && std::find(laws.begin(), laws.end(), law) == laws.end()) laws.push_back(law);
      }
    for (const std::string& l : laws) controller += (controller.empty() ? "" : ",") + l;
    if (controller.empty())
      throw UsageError(path + ": the recorded commands do not name their control law: give --controller LAW");
  }
  const std::size_t gaps = robot::fillGaps(samples, have, sc.dt);
  {
    // A change of the commanding law between recorded cycles is a switch event of the metrics.
    std::vector<std::string> seen;
    std::vector<signed char> law(last, -1);
    for (std::uint64_t k = 0; k < last; ++k) {
      if (!have[k]) continue;
      const std::string name = cycles.at(k).cmd->law().c_str();
      if (name.empty()) continue;
      auto it = std::find(seen.begin(), seen.end(), name);
      if (it == seen.end()) it = seen.insert(seen.end(), name);
      law[k] = static_cast<signed char>(std::min<long>(it - seen.begin(), 127));
    }
    robot::markSwitches(samples, have, law);
  }
  for (std::uint64_t k = 0; k < last; ++k) result.cycles[k].sample = samples[k];
  const MetricsInput in = metricsInputFor(sc, model, controller, samples);
  const Metrics metrics = computeMetrics(in);
  const std::string json = switches.appendTo(metricsToJson(metrics), audited);
  std::cerr << "singularis analyze: " << path << ": " << complete << " complete cycles of " << run_cycles << ", " << gaps
            << " gaps interpolated, " << two_commands << " cycles with two commands, " << undecodable
            << " messages not decodable\n";
  if (args.has("csv")) {
    std::ostringstream csv;
    writeCsv(result, in.region_names, csv);
    writeAtomically(args.get("csv"), csv.str());
  }
  if (args.has("json")) writeAtomically(args.get("json"), json + "\n");
  std::cout << json << "\n";
  return complete > 0 ? 0 : 1;
}

}  // namespace singularis::cli
