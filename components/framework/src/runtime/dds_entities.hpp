// The process's DDS entities: one DomainParticipant (the process's participant profile, named
// singularis/<deployment>/<process>), one Publisher, one Subscriber, one Topic per topic used, and
// every component's DataWriters and DataReaders (one per port binding, created with the binding's
// profile), with the local deliveries of the shared executor (a writer feeding an input of the same
// executor thread directly, without a DDS reader). Also the match wait before the first cycle.
//
// Threads: the thread calling start() creates everything and the one calling stop() deletes it;
// while running only the loader (on the switch service's thread, or a caller of loadComponent,
// one at a time under the switch coordinator's lock) creates a loaded component's endpoints.
// The other units (status, barrier, service) create their own writers and readers through
// publisher() / subscriber() / topic() during start(). No lock: those phases never overlap.
#pragma once

#include "discovery.hpp"
#include "instance.hpp"
#include "trust_filter.hpp"
#include "singularis/framework/participant.hpp"
#include "singularis/framework/type_advertisement.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace singularis::framework::rt {

class DdsEntities {
 public:
  explicit DdsEntities(const ProcessContext& ctx) : ctx_(ctx) {}

  // Loads the deployment's profile files and creates the participant. Throws RuntimeError.
  void open();
  DdsParticipant& participant() { return *participant_; }
  fdds::Publisher* publisher();
  fdds::Subscriber* subscriber();
  // The topic, registering its type on first use. Throws RuntimeError.
  fdds::Topic* topic(const std::string& name, const TopicType& type);

  // Describes every type the participant registered on the type topic (type_advertisement.hpp),
  // creating its writer on the first call: after connect() and the other units' topics, before
  // the first cycle, and again after a component was loaded. A type that cannot be described is a
  // warning (programs without its plugin cannot decode it); a writer Fast DDS refuses is an error.
  void advertiseTypes();

  // Every declared component's writers and readers, and the shared executor's local deliveries.
  // Throws RuntimeError naming the binding.
  void connect(InstanceList& instances);
  // A loaded component's endpoints, counted against `nd` (the deployment with the component). On
  // the shared executor, inputs delivered locally get no reader (their feeds wait in adopt_feeds
  // for the executor to adopt the component), and its writers feed the process's locally delivered
  // inputs of their topic. False with `why` when the process cannot connect it.
  bool connectLoaded(Instance& in, const Deployment& nd, bool on_executor, InstanceList& instances, std::string& why);
  // Deletes what connectLoaded created (a load that failed).
  void disconnectLoaded(Instance& in);

  // Waits until every endpoint of `instances` has matched what the deployment declares, calling
  // `poll` between checks (it may throw); throws RuntimeError naming each endpoint that did not.
  void waitForMatches(InstanceList& instances, const std::function<void()>& poll);
  // What of `in` has not matched yet, "; "-separated by port ("" when everything has).
  std::string unmatched(const Instance& in) const;
  // What `in`, data-triggered, waits for: each trigger input (only those without any sample when
  // `only_empty`: cycle 0), with the samples it received, how many writers matched, every writer
  // of its topic seen on the domain (participant, GUID, QoS, data representation) and the
  // incompatible QoS DDS found ("" when there is none to name).
  std::string waitingInputs(const Instance& in, bool only_empty) const;

  // Logs each writer's and reader's incompatible-QoS events not logged yet, naming the policy DDS
  // reported and every remote endpoint of the topic whose announced QoS would not match (its
  // participant's name and GUID prefix, what it offers or requests). The thread waiting for
  // matching (throttled = false) and Runtime::wait (throttled: at most once per 10 s); never a
  // component thread.
  void noticeIncompatible(InstanceList& instances, bool throttled);

  // Detaches every component's conditions and deletes every entity (delete_contained_entities).
  void close(InstanceList& instances);

  // The GUID prefix of the participant (open() first).
  GuidPrefix prefix() const;
  // Fixes the writers the process's inputs accept: those of this participant and of `others`
  // (what the other processes announced at the start barrier). Before the first cycle.
  void trustParticipants(const std::vector<GuidPrefix>& others);
  const TrustedWriters& trusted() const { return trusted_; }
  // What the participant's listener knows of the domain (remote participants' names).
  const Discovery& discovery() const { return discovery_; }
  // Logs, once per input, that it refused samples of writers outside the deployment (and with how
  // many so far, and the first such writer's GUID). Not a real-time thread: Runtime::wait, stop.
  void noticeForeign(InstanceList& instances) const;
  // Logs, once per writer and each time the count grows, that a writer which waits for its
  // readers (a lockstep writer's flow control) matched more readers than the deployment declares,
  // naming the remote readers of participants outside the deployment: one that does not
  // acknowledge stops the run (DdsWriter::write). Not a real-time thread: Runtime::wait.
  void noticeUndeclaredReaders(InstanceList& instances) const;

 private:
  // Whether both ends of binding `b` of `in` run on the shared executor, in `dep` where this
  // process is `here`: `in` is data-triggered and every writer of the topic is a data-triggered
  // component of this process.
  bool writtenOnSharedExecutor(const Instance& in, const PortBinding& b, const Deployment& dep,
                               const ProcessSpec* here) const;
  // Whether input `b` is delivered locally: the sample goes from the writer's port into the
  // reader's ring in the writer's update (the thread that will run the reader next), as well as to
  // DDS for every other reader (other processes, recorders): a lockstep cycle in one process costs
  // no DDS delivery, and nothing is lost or reordered. Such is every input written on the shared
  // executor (writtenOnSharedExecutor), except a trigger input that may not lose a cycle (lockstep,
  // or a lossless port) of a component whose other trigger inputs are not all local too: waiting
  // for one of those (from another process, through a Fast DDS thread that a loaded machine may
  // delay by tens of milliseconds) the component can fall behind its local inputs by more than
  // their rings hold, and a local delivery cannot hold a sample back as a DDS reader's KEEP_ALL
  // history does (Executor::drain); it would overwrite cycles not yet run. Such an input gets a
  // DDS reader (intra-process delivery). Seen: the metrics observer of a split lockstep
  // deployment, whose `truth` comes from the plant's process, lost cycles of its local `cmd`.
  bool isLocal(const Instance& in, const PortBinding& b, const Deployment& dep, const ProcessSpec* here) const;
  // The binding's writer or reader; `where` prefixes the error message.
  std::unique_ptr<DdsWriter> makeWriter(Instance& in, const PortBinding& b, const Deployment& dep,
                                        const std::string& where);
  DdsReader makeReader(Instance& in, const PortBinding& b, const Deployment& dep, const std::string& where);
  // The lockstep flow control of a KEEP_ALL writer, and the port's writer handle.
  void finishWriter(DdsWriter& w) const;
  // The component's thread waits on its readers' data-available conditions and its wake condition.
  static void attachConditions(Instance& in);
  static void detachConditions(Instance& in);

  struct Unmatched {
    const PortBinding* binding;
    std::string what;  // "N of M readers of topic 't' matched (DDS found an incompatible ... QoS)"
  };
  std::vector<Unmatched> unmatchedEndpoints(const Instance& in) const;

  // Our writer matching an outside reader does not mean that the reader has matched our writer
  // yet (that happens when the outsider processes our writer's announcement), and a VOLATILE
  // reader drops what a writer sent before it matched it: a lockstep loop would then wait forever
  // for the answer to a lost first sample. The deployment's own processes settle this at the start
  // barrier; an outsider cannot be observed, so a process with a writer of a topic that has
  // <external> readers waits kExternalReaderSettle after matching, before cycle 0 (interop.cyclone
  // lost model_state's cycle 0 to this 1 run in 9 without it).
  void settleExternalReaders(InstanceList& instances) const;
  static constexpr double kExternalReaderSettle = 1.0;  // s

  // The data-sharing domain of the deployment's endpoints (participant.hpp, dataSharingDomain): a
  // writer or reader outside the deployment (the default domain of its host) never shares memory
  // with them and reaches them through a transport instead.
  void restrictDataSharing(fdds::DataSharingQosPolicy& q) const;
  std::uint16_t data_sharing_domain_ = 0;

  EndpointQos qosOf(const DdsWriter& w) const;
  EndpointQos qosOf(const DdsReader& r) const;

  static constexpr std::int64_t kIncompatibleLogPeriodNs = 10'000'000'000;

  const ProcessContext& ctx_;
  Discovery discovery_;  // the participant's listener: declared before it, so it outlives it
  TrustedWriters trusted_;
  // The content filters of the trusted inputs (trust_filter.hpp): registered with the participant,
  // so declared before it and outliving it.
  TrustFilterFactory filters_{trusted_, discovery_};
  std::uint64_t filtered_topics_ = 0;  // for unique ContentFilteredTopic names
  std::uint64_t incompatible_seen_ = 0;
  std::int64_t incompatible_logged_ns_ = 0;
  std::unique_ptr<DdsParticipant> participant_;
  std::unique_ptr<TypeAdvertiser> types_;  // its writer belongs to participant_
};

}  // namespace singularis::framework::rt
