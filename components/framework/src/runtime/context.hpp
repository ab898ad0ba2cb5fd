// What every unit of the runtime reads: the deployment, the process, the options, where warnings
// go. Set by the Runtime facade before start() and constant after it, except for the two flags,
// which are atomic (see each).
//
// The units of the runtime, in dependency order (each includes only units above it):
//   context       this file: the process's constants, the clocks
//   trust         the deployment's participants, whose writers the inputs accept
//   discovery     what the participant's listener heard: remote participants, endpoints, incompatible QoS
//   instance      one component: its DDS endpoints, ports, statistics, lifecycle state
//   dds_entities  the participant, publisher, subscriber, topics; every component's endpoints
//   operators     who may ask the switch and load services; the requests refused
//   switch_groups the switch coordinator: the groups' words, switch requests, the switch log
//   executor      the threads that run the components (periodic, data-triggered, shared)
//   barrier       the start barrier and supervision of the deployment's other processes
//   status        the ComponentStatus publisher
//   loader        loading a component into the running process
//   service       the DDS switch and load services (request/reply topics)
//   runtime.cpp   the Runtime facade: owns one of each and wires them
#pragma once

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/security.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/runtime.hpp"

#include <time.h>

#include <atomic>
#include <cstdint>
#include <iostream>
#include <string>

namespace singularis::framework::rt {

inline std::int64_t monotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

inline std::int64_t realtimeNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

struct ProcessContext {
  ProcessContext(const Deployment& dep, ComponentRegistry& reg, RuntimeOptions o)
      : d(dep), registry(reg), opt(std::move(o)), log(opt.log ? *opt.log : std::cerr) {}

  const Deployment& d;
  const ProcessSpec* process = nullptr;
  ComponentRegistry& registry;
  RuntimeOptions opt;
  std::ostream& log;
  int domain = 0;
  double stop_time = 0.0;  // s of deployment time; 0: no limit

  // The component threads run: set by the executor when it has started them, cleared when it has
  // joined them (the thread calling start() / stop()); read by the switch and load services.
  std::atomic<bool> running{false};
  // stop() has begun: a switch or load waiting for the component threads gives up. Set once by the
  // thread calling stop().
  std::atomic<bool> stopping{false};

  // "process 'p'"
  std::string name() const { return "process '" + process->name + "'"; }
  double matchTimeout() const { return opt.match_timeout >= 0.0 ? opt.match_timeout : d.match_timeout; }
  // The DDS Security properties of this process's participants (its identity of the deployment's
  // keystore); empty without <security>.
  std::vector<std::pair<std::string, std::string>> participantProperties() const {
    return d.security.enabled ? securityProperties(d.security.path, processIdentity(process->name))
                              : std::vector<std::pair<std::string, std::string>>{};
  }
};

}  // namespace singularis::framework::rt
