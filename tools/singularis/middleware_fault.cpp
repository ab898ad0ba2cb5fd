#include "middleware_fault.hpp"

#include "singularis/framework/shm_cleanup.hpp"

#include <unistd.h>

#include <cxxabi.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <typeinfo>

namespace singularis::cli {
namespace {

// Written by the main thread before it is read by the handler (publish-by-flag: `g_ready`).
char g_program[64] = "singularis";
char g_process[128] = "";
char g_reason[768] = "";
std::atomic<bool> g_ready{false};
std::terminate_handler g_previous = nullptr;

void copy(char* to, std::size_t n, const std::string& from) { std::snprintf(to, n, "%s", from.c_str()); }

void say(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

[[noreturn]] void onTerminate() {
  const std::type_info* type = abi::__cxa_current_exception_type();
  if (type == nullptr || std::strstr(type->name(), "interprocess") == nullptr) {
    if (g_previous != nullptr) g_previous();
    std::abort();
  }
  const char* what = "?";
  try {
    std::rethrow_exception(std::current_exception());
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  char line[2048];
  if (g_ready.load(std::memory_order_acquire) && g_process[0] != '\0') {
    if (g_reason[0] != '\0') {
      std::snprintf(line, sizeof line, "process '%s': %s\n", g_process, g_reason);
      say(line);
    }
    std::snprintf(line, sizeof line, "%s: process '%s': ", g_program, g_process);
  } else {
    std::snprintf(line, sizeof line, "%s: ", g_program);
  }
  say(line);
  std::snprintf(line, sizeof line,
                "Fast DDS threw from one of its threads: %s (a shared-memory lock stayed held for 1 s, as by a "
                "peer process that was stopped or killed holding it): exiting without cleanup\n",
                what);
  say(line);
  singularis::framework::removeShmBeforeForcedExit();  // no peer may be left to remove our files
  std::_Exit(1);
}

}  // namespace

void installMiddlewareFaultHandler(const std::string& program) {
  copy(g_program, sizeof g_program, program);
  std::terminate_handler previous = std::set_terminate(onTerminate);
  if (previous != onTerminate) g_previous = previous;
}

void setMiddlewareFaultContext(const std::string& process, const std::string& reason) {
  g_ready.store(false, std::memory_order_release);
  copy(g_process, sizeof g_process, process);
  copy(g_reason, sizeof g_reason, reason);
  g_ready.store(true, std::memory_order_release);
}

}  // namespace singularis::cli
