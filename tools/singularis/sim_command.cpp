// singularis sim: a scenario against the ODE plant in a direct-call loop (no DDS).
#include "args.hpp"
#include "output_path.hpp"
#include "commands.hpp"
#include "report.hpp"

#include "singularis/control/families.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/sim/benchmark.hpp"
#include "singularis/sim/simulation.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace singularis::cli {
namespace {

// Writes `text` to `path` whole or not at all (no partial or temporary file is left).
void writeFileAtomically(const std::string& path, const std::string& text) {
  try {
    framework::writeFileAtomically(path, text);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

std::vector<std::string> regionNames(const Scenario& sc) {
  const Model model = buildModelFromUrdfFile(sc.urdf);
  return metricsInputFor(sc, model, "osc", {}).region_names;
}

// The measurement and plant settings a scenario runs with, overridden from the command line:
// --ideal (frictionless plant, exact q and q̇: the idealisation, for comparison), then
// --friction, --velocity, --encoder-counts, --noise, --seed, --payload one by one.
void applyConditions(const Args& args, Scenario& sc) {
  if (args.has("ideal")) makeIdeal(sc);
  if (args.has("friction")) sc.friction = parseChoice(args.get("friction"), {"on", "off"}, "--friction") == "on";
  if (args.has("velocity")) {
    const std::string v = parseChoice(args.get("velocity"), {"estimated", "difference", "exact"}, "--velocity");
    parseVelocity(v.c_str(), sc.sensors.velocity);
  }
  if (args.has("encoder-counts")) {
    // Whole counts per revolution; 2^30 is far beyond any encoder (the best absolute ones give 2^27).
    sc.sensors.encoder_counts = static_cast<double>(
        parseInteger(args.get("encoder-counts"), "encoder-counts", 0, 1LL << 30, "counts per revolution"));
  }
  if (args.has("noise")) {
    sc.sensors.noise_counts = parseNumberIn(args.get("noise"), "noise", 0.0, 1000.0, "counts (standard deviation)");
  }
  if (args.has("seed")) {
    sc.sensors.seed = static_cast<std::uint64_t>(parseInteger(args.get("seed"), "seed", 0, 999999999999999999LL, "a seed"));
  }
  if (args.has("payload")) {
    // A payload at the flange: an arm of this class carries kilograms, 1000 kg is beyond every arm.
    sc.payload_mass = parseNumberIn(args.get("payload"), "payload", 0.0, 1000.0, "a mass, kg");
  }
  if (args.has("s0-scale")) {
    const double f = parseNumberIn(args.get("s0-scale"), "s0-scale", 0.0, 100.0, "a factor", true);
    sc.regions.wrist *= f;
    sc.regions.elbow *= f;
    sc.regions.shoulder *= f;
  }
}

// The controller of a run: the law's, with --friction-compensation on|off (default: on exactly when
// the plant has friction).
ControllerConfig configFor(const Args& args, const std::string& law, const Scenario& sc) {
  ControllerConfig cfg = controllerConfigFor(law, sc);
  if (args.has("friction-compensation"))
    cfg.friction_compensation =
        parseChoice(args.get("friction-compensation"), {"on", "off"}, "--friction-compensation") == "on";
  if (args.has("friction-handling"))
    parseFrictionHandling(parseChoice(args.get("friction-handling"), frictionHandlingNames(), "--friction-handling"),
                          cfg.friction);
  if (args.has("friction-set")) {  // NAME=VALUE,... (friction.hpp's constants, for sweeps)
    std::stringstream ss(args.get("friction-set"));
    for (std::string kv; std::getline(ss, kv, ',');) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw UsageError("--friction-set: expected NAME=VALUE, got '" + kv + "'");
      std::string error;
      if (!setFrictionConstant(cfg.friction, kv.substr(0, eq), parseNumber(kv.substr(eq + 1), "--friction-set"), error))
        throw UsageError("--friction-set: " + error);
    }
  }
  return cfg;
}

// A comma-separated list of names: at least one, none empty ("a,,b", "," and "" are refused).
std::vector<std::string> splitNames(const Args& args, const char* option, const char* what) {
  const std::string s = args.get(option);
  std::vector<std::string> v;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) v.push_back(item);
  if (!s.empty() && s.back() == ',') v.emplace_back();
  if (v.empty()) throw UsageError(std::string("--") + option + ": expected at least one " + what + " name");
  for (const std::string& item : v)
    if (item.empty())
      throw UsageError(std::string("--") + option + ": empty " + what + " name in '" + s +
                       "' (expected names separated by single commas)");
  return v;
}

// A whole number >= lo given to an option.
long long wholeNumber(const Args& args, const char* option, long long fallback, long long lo) {
  if (!args.has(option)) return fallback;
  const double v = parseNumber(args.get(option), std::string("--") + option);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > 1e15)
    throw UsageError(std::string("--") + option + ": expected a whole number >= " + std::to_string(lo) + ", got '" +
                     args.get(option) + "'");
  return static_cast<long long>(v);
}

// singularis sim --family: the held-out benchmark (components/sim/benchmark.hpp).
int runFamilies(const Args& args, int argc, char** argv) {
  for (const char* o : {"scenario", "controller", "compare", "csv", "scenarios", "seed"})
    if (args.has(o))
      throw UsageError(std::string("--family runs generated paths: --") + o +
                       " does not apply (each path draws its own noise seed; --first/--paths choose paths)");
  BenchmarkRequest req;
  for (const std::string& f : splitNames(args, "family", "family")) {
    if (f == "all") {
      for (const FamilySpec& spec : scenarioFamilies()) req.families.push_back(spec.name);
      continue;
    }
    try {
      familyByName(f);
    } catch (const ScenarioError& e) {
      throw UsageError(std::string("--family: ") + e.what() + " or all");
    }
    req.families.push_back(f);
  }
  const std::string set = args.getOr("set", "test");
  if (!parsePathSet(set, req.set)) throw UsageError("--set: expected train or test, got '" + set + "'");
  req.paths = static_cast<int>(wholeNumber(args, "paths", 200, 1));
  req.first = static_cast<std::uint64_t>(wholeNumber(args, "first", 0, 0));
  req.jobs = static_cast<int>(wholeNumber(args, "jobs", 1, 1));
  if (args.has("write-scenario")) {
    if (req.families.size() != 1) throw UsageError("--write-scenario: give one --family");
    const FamilyPath p = generatePath(familyByName(req.families.front()), req.set, req.first);
    writeFileAtomically(args.get("write-scenario"), p.xml);
    std::cerr << "singularis sim: " << p.scenario.name << " written to " << args.get("write-scenario") << "\n";
    return 0;
  }
  req.controllers = args.has("controllers") ? splitNames(args, "controllers", "controller") : controlLawNames();
  {
    const Scenario probe = loadScenario(familyByName(req.families.front()).base);
    for (const auto& c : req.controllers) controllerConfigFor(c, probe);  // unknown names: exit 2 before running
  }
  req.conditions = [&args](Scenario& sc) { applyConditions(args, sc); };
  req.config = [&args](const std::string& law, const Scenario& sc) { return configFor(args, law, sc); };
  std::string command = "singularis";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    command += " " + a;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<FamilyResult> results;
  for (const std::string& f : req.families) {  // one at a time, to report each as it finishes
    BenchmarkRequest one = req;
    one.families = {f};
    auto r = runBenchmark(one);
    std::cerr << "  " << f << ": " << r.front().paths.size() << " paths x " << req.controllers.size()
              << " controllers, generated in " << std::fixed << std::setprecision(1) << r.front().generate_seconds
              << " s, run in " << r.front().run_seconds << " s (" << req.jobs << " jobs)\n";
    results.push_back(std::move(r.front()));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string md = benchmarkMarkdown(results, req, command, wall);
  std::cout << md;
  if (args.has("markdown")) writeFileAtomically(args.get("markdown"), md);
  if (args.has("json")) writeFileAtomically(args.get("json"), benchmarkJson(results, req, command, wall) + "\n");
  return 0;
}

}  // namespace

int runSimCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("sim"));
  checkOutputPaths(args, {"csv", "json", "markdown", "write-scenario"});  // before anything runs: an existing file needs --overwrite
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  // Every output is checked before anything runs (a device, a directory or a file named twice is
  // refused).
  checkOutputOptions(args, {"csv", "json", "markdown", "write-scenario"});
  if (args.has("family")) return runFamilies(args, argc, argv);
  for (const char* o : {"set", "paths", "first", "jobs", "write-scenario"})
    if (args.has(o)) throw UsageError(std::string("--") + o + " is an option of --family");
  if (args.has("compare")) {
    if (args.has("csv")) throw UsageError("--csv is for one run; --compare writes --json and --markdown");
    for (const char* one : {"scenario", "controller"})
      if (args.has(one))
        throw UsageError(std::string("--") + one + " is for one run; --compare takes --scenarios and --controllers");
    std::vector<std::string> scenarios = scenarioNames(), controllers = controlLawNames();
    if (args.has("scenarios")) scenarios = splitNames(args, "scenarios", "scenario");
    if (args.has("controllers")) controllers = splitNames(args, "controllers", "controller");
    std::vector<Scenario> loaded;
    for (const auto& s : scenarios) {
      loaded.push_back(loadScenario(s));
      applyConditions(args, loaded.back());
    }
    for (const auto& c : controllers) controllerConfigFor(c, loaded.front());  // validates names up front
    std::vector<nlohmann::ordered_json> all;
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    for (const auto& sc : loaded)
      for (const auto& c : controllers) {
        const SimResult r = runSimulation(sc, c, configFor(args, c, sc));
        all.push_back(nlohmann::ordered_json::parse(metricsToJson(r.metrics)));
        j.push_back(all.back());
        std::cerr << "  " << sc.name << " / " << c << ": " << r.cycles.size() << " cycles in " << std::fixed
                  << std::setprecision(2) << r.wall_seconds << " s"
                  << (r.safety_text.empty() ? std::string() : "; a deployment would have stopped: " + r.safety_text)
                  << "\n";
      }
    const std::string table = metricsMarkdownTable(all);
    std::cout << table;
    if (args.has("markdown")) writeFileAtomically(args.get("markdown"), table);
    if (args.has("json")) writeFileAtomically(args.get("json"), j.dump(2) + "\n");
    return 0;
  }
  for (const char* many : {"scenarios", "controllers", "markdown"})
    if (args.has(many)) throw UsageError(std::string("--") + many + " goes with --compare");
  Scenario sc = loadScenario(args.get("scenario"));
  applyConditions(args, sc);
  const std::string controller = args.get("controller");
  controllerConfigFor(controller, sc);  // validate before running
  const SimResult r = runSimulation(sc, controller, configFor(args, controller, sc));
  const std::string json = metricsToJson(r.metrics);
  if (args.has("csv")) {
    std::ostringstream csv;
    writeCsv(r, regionNames(sc), csv);
    writeFileAtomically(args.get("csv"), csv.str());
  }
  if (args.has("json")) writeFileAtomically(args.get("json"), json + "\n");
  std::cout << json << "\n";
  // The safety monitor is report-only here (docs/plant.md): the run went to its end.
  if (!r.safety_text.empty())
    std::cerr << "singularis sim: note: " << r.safety_text
              << " (report only in sim: a deployment of this run would have held the arm and stopped there)\n";
  return 0;
}

}  // namespace singularis::cli
