// The live bridge: serves the DDS topics of a running deployment to Foxglove WebSocket clients
// (protocol "foxglove.websocket.v1": serverInfo, advertise, subscribe, unsubscribe, binary
// message data), live.
//
// It subscribes like the recorder (the same raw readers, RawType, type catalog and topic
// discovery: singularis/record/raw_reader.hpp), but its readers are best-effort: a reliable
// writer never waits for the bridge's acknowledgements, so a lockstep loop keeps its pace and a
// realtime one never blocks (a sample the bridge misses is simply not shown). With `reliable`
// the readers follow the writers like the recorder's (lossless, for a deployment started with
// deploy --extra-readers 1, whose writers wait for them; a lockstep loop then goes at the
// bridge's pace). It advertises each topic
// as a channel with encoding "cdr" and its type's self-contained IDL as an "omgidl" schema; a
// message frame's payload is the sample's bytes as DDS delivered them (encapsulation + CDR),
// exactly what the recorder writes to MCAP, and its timestamp the reception time (the
// recorder's log time), ns since the Unix epoch.
//
// Never in the way of the loop: the bridge is its own process with its own participant; a DDS
// listener only copies each sample into a bounded queue per subscribed client (slots reused, no
// allocation once warm; the oldest message dropped and counted when full) and wakes the server
// thread, which alone touches sockets and never blocks on one (a client whose socket is full
// gets nothing more until it drains, so its queue overflows instead).
//
// Beside the DDS topics (capabilities announced in serverInfo):
//  * the robot's channels /robot_description, /joint_states and /tf (BridgeOptions::robot), the
//    messages a recording carries (record::foxglove), derived from the joint-state samples;
//  * `time`: with LogTime::kSim the frames' timestamps are epoch + the samples' CycleStamp time
//    (simulated time in lockstep) and the server's time messages follow the newest sample;
//  * `clientPublish`: a client's JSON message on the channel it advertised for
//    singularis/switch/request asks for a controller switch, handed to BridgeOptions::switcher
//    (which sends it as `singularis switch` does) on a worker thread; the answer comes back as a
//    status message;
//  * `parameters`: getParameters answers BridgeOptions::parameters (read only);
//  * over HTTP on the same port: the web view (web_root) and a recording (/recording.mcap).
#pragma once

#include "singularis/bridge/topic_source.hpp"
#include "singularis/record/foxglove.hpp"
#include "singularis/record/recorder.hpp"
#include "singularis/websocket/server.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace singularis::bridge {

// The robot's derived channels.
struct RobotFeed {
  std::shared_ptr<const record::foxglove::RobotMessages> robot;  // null: no robot channels
  std::string joint_state_topic;                                  // the DDS topic they derive from
  // Decodes one raw sample of that topic (encapsulation + CDR): its joint count and q, qd and the
  // applied torque (valid until the next call); false if it does not decode. Called on the DDS
  // listener thread, one call at a time.
  std::function<bool(const std::uint8_t*, std::size_t, int& dof, const double*& q, const double*& qd,
                     const double*& tau)>
      decode;
};

// A switch asked for by a client (clientPublish on singularis/switch/request).
struct SwitchAsk {
  std::vector<std::string> activate, deactivate;
  bool best_effort = false;
  double timeout = 2.0;  // s
  std::string client;    // who asked (for the messages): "ws client N (ADDRESS)"
};
struct SwitchAnswer {
  bool done = false;
  std::string message;  // what `singularis switch` would print (switched ..., or why refused)
};

// A parameter as the protocol carries it.
struct Parameter {
  std::string name;
  enum class Kind { kString, kNumber, kBool } kind = Kind::kString;
  std::string text;  // kString
  double number = 0.0;
  bool flag = false;
};

struct BridgeOptions {
  int domain = 0;
  std::vector<std::pair<std::string, std::string>> participant_properties;  // DDS Security; empty: none
  TopicSource topics;                         // which topics, of which types (topic_source.hpp)
  std::string address = "127.0.0.1";
  int port = 8765;                            // 0: any free port
  bool reliable = false;                      // readers follow the writers' reliability (see above)
  std::size_t queue_depth = 1024;             // messages per client before the oldest is dropped
  std::size_t socket_backlog = 1u << 20;      // bytes unsent to a client before its queue stops draining
  // Connection limits (websocket::ServerOptions: max_clients, max_per_address,
  // handshake_timeout_ms, idle_timeout_ms); address, port, subprotocol and max_message are set here.
  websocket::ServerOptions limits;
  record::LogTime log_time = record::LogTime::kReceive;  // kSim: the `time` capability (above)
  std::uint64_t log_time_epoch = 0;                       // kSim: ns since the Unix epoch
  RobotFeed robot;
  // Does a switch (blocking, off the server thread); empty: no clientPublish capability.
  std::function<SwitchAnswer(const SwitchAsk&)> switcher;
  std::vector<Parameter> parameters;          // the `parameters` capability when not empty
  std::map<std::string, std::string> metadata;  // serverInfo.metadata (besides "domain")
  std::string web_root;                       // directory of the web view (index.html, app.js); empty: none
  std::string recording;                      // an MCAP file served at /recording.mcap; empty: none
  std::ostream* log = nullptr;                // messages (default std::cerr)
};

struct TopicTraffic {
  std::string topic, dds_type;
  std::uint64_t received = 0;  // samples taken from DDS
  std::uint64_t sent = 0;      // frames queued to clients' sockets (summed over clients)
  std::uint64_t dropped = 0;   // dropped from client queues: full, or left when the client closed or
                               // unsubscribed (summed over clients); sent + dropped = what was queued
};

struct BridgeSummary {
  std::uint64_t clients = 0;  // clients that connected (completed the handshake)
  std::uint64_t sent = 0, dropped = 0;
  std::vector<TopicTraffic> topics;
};

class Bridge {
 public:
  // Binds the server (throws websocket::BindError), creates the participant and the readers of
  // the known topics (throws std::runtime_error).
  explicit Bridge(BridgeOptions options);
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  int port() const;
  // Serves until `stop` becomes true (polled every 20 ms at most), then closes the clients.
  void run(const std::atomic<bool>& stop);
  BridgeSummary summary() const;
  // "N clients, M messages sent, D dropped"
  static std::string formatSummary(const BridgeSummary& s);
  static std::string formatTopics(const BridgeSummary& s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace singularis::bridge
