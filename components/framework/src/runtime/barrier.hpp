// The start barrier and supervision of a deployment's other processes (deployments of more than
// one process).
//
// States, on topic singularis/processes (ProcessState, reliable, transient-local): each process says
// when all its endpoints have matched (READY, with a proposal for the epoch of periodic triggers),
// waits until every process has, says so (SYNCED, with a new proposal) and waits until every
// process has said that too, then says RUNNING, then STOPPING or FAILED. (One round is not a
// barrier: a process that saw every READY went on while a peer whose discovery of a third one
// waited for the next participant announcement, 2 s, had not; the first one's plant then ran
// 1.8 s without a command, over its budget, and a short run's peers ran 0 cycles.) Every state also names the
// process's data participant (its GUID prefix): when the barrier completes, arrive() has the set of
// the deployment's participants, whose writers alone the process's inputs then accept (trust.hpp).
// Two participants announcing one process READY are a start failure.
//
// Liveliness, on topic singularis/heartbeat (ProcessState, best-effort, volatile): from create()
// until release(), a supervision thread of each process announces it every lease/5; once every
// process is ready and has been heard from (arrive), it declares a peer failed when it has not been heard from for the deployment's lease
// (LivelinessSpec): dead, stopped (SIGSTOP) or unreachable. Our own heartbeat rather than DDS
// liveliness QoS: Fast DDS 2.9 asserts AUTOMATIC and MANUAL_BY_PARTICIPANT liveliness of a remote
// writer whenever any writer of that kind is alive, whatever its participant (eProsima/Fast-DDS
// #4373, fixed after 2.9), so a process killed beside two live ones was never reported. The thread
// also measures its own wake-ups: a gap longer than the lease means this process was not running
// (stopped or starved), and then it is this process that failed, never a peer it could not hear
// while it was not running. A peer's announced STOPPING or FAILED is read by the same thread.
//
// Both travel on a participant of their own that uses UDP only (ParticipantOptions::udp_only),
// from the process's participant profile: a peer killed inside a shared-memory operation can make
// a shared-memory sender wait 1 s (Fast DDS's interprocess lock timeout), longer than a lease.
//
// Threads: create(), arrive() and pollStarting() run on the thread calling Runtime::start();
// publish() on that thread or the one calling stop(); poll() on the thread calling
// Runtime::wait(); the supervision thread from create() to release(). What the supervision thread
// finds (the outcome, who beats) is guarded by mutex_; everything else is touched by one thread at a time.
#pragma once

#include "dds_entities.hpp"

#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/common/InstanceHandle.hpp>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace singularis::framework::rt {

class ProcessBarrier {
 public:
  explicit ProcessBarrier(const ProcessContext& ctx) : ctx_(ctx) {}

  // The process-state writer and reader (nothing with a single process); `data_participant` is
  // the GUID prefix of the process's data participant, announced in every state (trust.hpp).
  // Throws RuntimeError.
  void create(const GuidPrefix& data_participant);
  bool active() const { return writer_ != nullptr; }
  // This process's state (a warning if it cannot be written).
  void publish(std::uint16_t state, std::int64_t epoch, const std::string& reason);
  // A reader that has matched a writer from the writer's side only may still drop its first
  // samples: each process therefore says when all of its own endpoints have matched, and no
  // process activates a component before every process of the deployment has said so. Returns
  // the largest epoch proposed (or a proposal of its own with a single process). Throws
  // RuntimeError on a timeout, another process's failure or a cancelled start.
  std::int64_t arrive(double timeout);
  // While starting: records which processes are ready (and their epoch proposals) and which data
  // participant each one announced; throws if another process failed to start, if two
  // participants claim one process, or if the start was cancelled (a signal).
  void pollStarting();
  // The data participants the other processes announced (once arrive() has returned: the set is
  // then complete; what arrives later is not read here).
  const std::vector<GuidPrefix>& peerParticipants() const { return peers_; }
  // Whether another process of the deployment has stopped (kPeerStopped), failed or died
  // (kPeerFailed), or this process was itself not running for longer than the lease (kError);
  // `reason` names the process and why. The first such finding is kept.
  std::optional<Runtime::WaitResult> poll(std::string& reason);
  // The threads that set their own scheduling (the supervision thread's id, once it runs): the
  // process's policy is not applied to them (Runtime's raise, scheduling.hpp).
  std::vector<long> ownScheduledThreads() const;
  // Stops the supervision thread and deletes the supervision participant. Idempotent.
  void release();
  ~ProcessBarrier() { release(); }

 private:
  // The supervision thread: heartbeats, peers' states, the lease.
  void supervise();
  // Takes the peers' states (supervision thread): a STOPPING or FAILED peer is an outcome, and is
  // no longer expected to beat.
  void takeStates(std::map<std::string, bool>& gone);
  void setOutcome(Runtime::WaitResult r, const std::string& reason);

  const ProcessContext& ctx_;
  std::unique_ptr<DdsParticipant> participant_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  fdds::DataWriter* beat_writer_ = nullptr;
  fdds::DataReader* beat_reader_ = nullptr;
  std::map<std::string, std::int64_t> ready_;  // processes ready, with their epoch proposal
  std::map<std::string, std::int64_t> synced_;  // processes past the first round, with their second proposal
  // Process -> the data participant it announced when READY, and (only used for a process whose
  // READY this process did not see) when RUNNING. A process killed with SIGKILL leaves its last
  // state, RUNNING, on the domain until its participant's lease expires: a copy of it started
  // meanwhile does not clash with that ghost; two READY claims do.
  GuidPrefix own_participant_{};
  std::map<std::string, GuidPrefix> ready_claims_, running_claims_;
  std::vector<GuidPrefix> peers_;  // each other process's data participant, by arrive()
  std::atomic<std::uint16_t> state_{0};        // this process's last published state, for the heartbeat

  std::thread thread_;
  std::atomic<long> thread_id_{0};  // the supervision thread's kernel id (0: not running yet)
  std::atomic<bool> quit_{false};
  std::atomic<bool> armed_{false};  // arrive() has heard every peer: the lease holds
  std::mutex mutex_;                // guards heard_, beating_, outcome_ and outcome_reason_
  std::map<std::string, std::int64_t> heard_;  // peer -> when last heard from (CLOCK_MONOTONIC)
  std::map<std::string, GuidPrefix> beating_;  // peer -> the data participant its last heartbeat named
  std::optional<Runtime::WaitResult> outcome_;
  std::string outcome_reason_;
};

}  // namespace singularis::framework::rt
