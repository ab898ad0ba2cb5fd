// singularis sim: a scenario against the ODE plant in a direct-call loop (no DDS).
#include "args.hpp"
#include "commands.hpp"

#include "singularis/sim/simulation.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace singularis::cli {
namespace {

// Writes `text` to `path` through a temporary file, so a failed run leaves no partial file.
void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw UsageError("cannot write '" + path + "'");
    out << text;
    if (!out) throw UsageError("cannot write '" + path + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw UsageError("cannot write '" + path + "'");
}

std::vector<std::string> regionNames(const Scenario& sc) {
  const Model model = buildModelFromUrdfFile(sc.urdf);
  return metricsInputFor(sc, model, "osc", {}).region_names;
}

// `precision` significant digits, no exponent for ordinary magnitudes.
std::string fmt(const std::optional<double>& v, int precision) {
  if (!v) return "–";
  std::ostringstream s;
  s << std::setprecision(precision) << *v;
  return s.str();
}
std::string fmt(double v, int precision) { return fmt(std::optional<double>(v), precision); }

std::string crossings(const Metrics& m) {
  std::string s;
  for (const auto& [k, v] : m.boundary_crossings)
    if (v > 0) s += (s.empty() ? "" : " ") + k + ":" + std::to_string(v);
  return s.empty() ? "0" : s;
}

std::string markdownTable(const std::vector<Metrics>& all) {
  std::ostringstream o;
  o << "| scenario | controller | time to goal s | final mm | max err mm | rms err mm | max ori deg | rms inside mm "
       "| max Δτ N·m | max Δτ exit N·m | crossings | inside s | jerk | peak τ/lim | sat cycles | peak q̇ rad/s |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : all) {
    o << "| " << m.scenario << " | " << m.controller << " | " << fmt(m.time_to_goal_s, 4) << " | "
      << fmt(m.final_position_error_mm, 3) << " | " << fmt(m.max_position_error_mm, 3) << " | "
      << fmt(m.rms_position_error_mm, 3) << " | " << fmt(m.max_orientation_error_deg, 3) << " | "
      << fmt(m.rms_error_inside_mm, 3) << " | " << fmt(m.max_torque_jump, 3) << " | " << fmt(m.max_torque_jump_at_exit, 3)
      << " | " << crossings(m) << " | " << fmt(m.time_inside_s, 3) << " | " << std::setprecision(3)
      << m.jerk_integral << " | " << fmt(m.peak_torque_ratio, 3) << " | "
      << m.saturated_cycles << " | " << fmt(m.peak_joint_speed, 3) << " |\n";
  }
  return o.str();
}

}  // namespace

int runSimCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, {"scenario", "controller", "csv", "json", "markdown", "scenarios", "controllers"},
                  {"compare"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  if (args.has("compare")) {
    if (args.has("csv")) throw UsageError("--csv is for one run; --compare writes --json and --markdown");
    std::vector<std::string> scenarios = scenarioNames(), controllers = controlLawNames();
    auto split = [](const std::string& s) {
      std::vector<std::string> v;
      std::stringstream ss(s);
      for (std::string item; std::getline(ss, item, ',');) v.push_back(item);
      return v;
    };
    if (args.has("scenarios")) scenarios = split(args.get("scenarios"));
    if (args.has("controllers")) controllers = split(args.get("controllers"));
    std::vector<Scenario> loaded;
    for (const auto& s : scenarios) loaded.push_back(loadScenario(s));
    for (const auto& c : controllers) controllerConfigFor(c, loaded.front());  // validates names up front
    std::vector<Metrics> all;
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    for (const auto& sc : loaded)
      for (const auto& c : controllers) {
        const SimResult r = runSimulation(sc, c);
        all.push_back(r.metrics);
        j.push_back(nlohmann::ordered_json::parse(metricsToJson(r.metrics)));
        std::cerr << "  " << sc.name << " / " << c << ": " << r.cycles.size() << " cycles in " << std::fixed
                  << std::setprecision(2) << r.wall_seconds << " s\n";
      }
    const std::string table = markdownTable(all);
    std::cout << table;
    if (args.has("markdown")) writeFileAtomically(args.get("markdown"), table);
    if (args.has("json")) writeFileAtomically(args.get("json"), j.dump(2) + "\n");
    return 0;
  }
  const Scenario sc = loadScenario(args.get("scenario"));
  const std::string controller = args.get("controller");
  controllerConfigFor(controller, sc);  // validate before running
  const SimResult r = runSimulation(sc, controller);
  const std::string json = metricsToJson(r.metrics);
  if (args.has("csv")) {
    std::ostringstream csv;
    writeCsv(r, regionNames(sc), csv);
    writeFileAtomically(args.get("csv"), csv.str());
  }
  if (args.has("json")) writeFileAtomically(args.get("json"), json + "\n");
  std::cout << json << "\n";
  return 0;
}

}  // namespace singularis::cli
