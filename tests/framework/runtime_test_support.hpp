// What the runtime tests share: validating a test deployment, a runtime on a test domain, waiting
// for a condition, a component's last cycle from the runtime's report, and starting the two
// participants of a split deployment together.
#pragma once

#include "singularis/framework/runtime.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <string>
#include <thread>

namespace fwtest {

inline singularis::framework::ValidationResult validated(const std::string& file,
                                                         singularis::framework::ComponentRegistry& reg) {
  singularis::framework::ValidateOptions o;
  o.plugin_path = {FWTEST_PLUGIN_DIR};
  singularis::framework::ValidationResult r =
      singularis::framework::validateDeployment(std::string(FWTEST_DIR) + "/" + file, reg, o);
  EXPECT_TRUE(r.ok()) << r.diagnostics.format();
  return r;
}

inline singularis::framework::RuntimeOptions onDomain(int domain) {
  singularis::framework::RuntimeOptions o;
  o.domain = domain;
  return o;
}

template <class Pred>
bool waitFor(Pred pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return pred();
}

inline std::uint64_t lastCycle(const singularis::framework::Runtime& rt, const std::string& name) {
  for (const singularis::framework::ComponentReport& r : rt.report())
    if (r.name == name) return r.last_cycle;
  return 0;
}

// Starts `a` and `b` together (each start() waits for the other's writers and readers); the
// exception of either start, or none.
inline std::exception_ptr startTogether(singularis::framework::Runtime& a, singularis::framework::Runtime& b) {
  std::exception_ptr failure;
  std::thread other([&] {
    try {
      b.start();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  try {
    a.start();
  } catch (...) {
    other.join();
    return std::current_exception();
  }
  other.join();
  return failure;
}

}  // namespace fwtest
