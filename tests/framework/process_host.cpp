// Runs one process of a deployment with the test components, as `singularis deploy --process`
// will: validates the file, starts the process, runs until SIGTERM/SIGINT (or until a component
// finishes, with --until-finished), stops cleanly. Exit status 0 if no component failed.
//   framework_test_host FILE PROCESS DOMAIN [--until-finished] [--timeout S]
#include "singularis/framework/runtime.hpp"
#include "test_components.hpp"

#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>

namespace {
volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace singularis::framework;
  if (argc < 4) {
    std::cerr << "usage: framework_test_host FILE PROCESS DOMAIN [--until-finished] [--timeout S]\n";
    return 2;
  }
  bool until_finished = false;
  double timeout = 60.0;
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--until-finished") until_finished = true;
    if (a == "--timeout" && i + 1 < argc) timeout = std::atof(argv[++i]);
  }
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidateOptions vo;
  vo.plugin_path = {FWTEST_PLUGIN_DIR};
  ValidationResult v = validateDeployment(argv[1], reg, vo);
  std::cerr << v.diagnostics.format();
  if (!v.ok()) return 2;
  RuntimeOptions ro;
  ro.domain = std::atoi(argv[3]);
  try {
    Runtime rt(v.deployment, argv[2], reg, ro);
    rt.start();
    double waited = 0.0;
    Runtime::WaitResult result = Runtime::WaitResult::kTimeout;
    while (!g_stop && waited < timeout) {
      result = rt.wait(0.02);
      if (result == Runtime::WaitResult::kError) break;
      if (until_finished && result == Runtime::WaitResult::kFinished) break;
      waited += 0.02;
    }
    rt.stop();
    std::cerr << formatReport(rt.report());
    if (result == Runtime::WaitResult::kError) return 1;
    if (!g_stop && !(until_finished && result == Runtime::WaitResult::kFinished)) return 3;  // timed out
    return 0;
  } catch (const RuntimeError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
