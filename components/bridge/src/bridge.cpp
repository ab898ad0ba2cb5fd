#include "singularis/bridge/bridge.hpp"
#include "singularis/record/type_catalog.hpp"

#include "client_queue.hpp"
#include "switch_worker.hpp"
#include "web_files.hpp"

#include "singularis/framework/participant.hpp"
#include "singularis/record/raw_reader.hpp"
#include "singularis/record/raw_type.hpp"
#include "singularis/record/sample_stamp.hpp"
#include "singularis/websocket/server.hpp"

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace singularis::bridge {

namespace fdds = eprosima::fastdds::dds;
namespace ws = websocket;
using eprosima::fastrtps::types::ReturnCode_t;
using json = nlohmann::json;
using detail::Client;
using detail::Slot;

namespace {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kMessageData = 0x01;
constexpr std::uint8_t kTime = 0x02;
constexpr std::uint8_t kClientMessageData = 0x01;
constexpr const char* kSwitchTopic = "singularis/switch/request";

std::uint64_t toNs(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::uint64_t>(t.seconds()) * 1000000000ULL + t.nanosec();
}

std::uint64_t wallNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

json parameterJson(const Parameter& p) {
  switch (p.kind) {
    case Parameter::Kind::kNumber:
      return {{"name", p.name}, {"value", p.number}, {"type", "float64"}};
    case Parameter::Kind::kBool:
      return {{"name", p.name}, {"value", p.flag}};
    default:
      return {{"name", p.name}, {"value", p.text}};
  }
}

// ws://HOST:PORT/?rate=N (1 to 100000 messages a second per channel): the interval, ns; 0 for
// none (or anything else).
std::uint64_t rateInterval(const std::string& target) {
  const std::size_t q = target.find("rate=");
  if (q == std::string::npos || (q > 0 && target[q - 1] != '?' && target[q - 1] != '&')) return 0;
  char* end = nullptr;
  const double rate = std::strtod(target.c_str() + q + 5, &end);
  if (!(rate >= 1.0 && rate <= 100000.0)) return 0;
  return static_cast<std::uint64_t>(1e9 / rate);
}

// The names of a switch request's "activate" / "deactivate": a string or an array of strings.
bool switchNames(const json& j, const char* key, std::vector<std::string>& out, std::string& error) {
  if (!j.contains(key)) return true;
  const json& v = j[key];
  if (v.is_string()) {
    out.push_back(v.get<std::string>());
    return true;
  }
  if (v.is_array()) {
    for (const json& n : v) {
      if (!n.is_string()) {
        error = std::string("\"") + key + "\" must be a name or an array of names";
        return false;
      }
      out.push_back(n.get<std::string>());
    }
    return true;
  }
  error = std::string("\"") + key + "\" must be a name or an array of names";
  return false;
}

}  // namespace

struct Bridge::Impl : fdds::DomainParticipantListener {
  struct Track : fdds::DataReaderListener {
    Impl* owner = nullptr;
    std::uint32_t channel = 0;
    std::string topic, dds_type, idl;
    bool reliable = false;  // the reader's reliability
    bool stamped = false;   // its samples start with a CycleStamp (LogTime::kSim reads it)
    // A derived channel (/robot_description, /joint_states, /tf): no reader; schemaEncoding ros2msg.
    bool derived = false;
    std::string schema_encoding = "omgidl";
    fdds::TopicDescription* dds_topic = nullptr;
    fdds::DataReader* reader = nullptr;
    TopicTraffic traffic;  // guarded by owner->mutex
    void on_data_available(fdds::DataReader* r) override { owner->take(*this, *r); }
  };

  BridgeOptions opt;
  std::ostream& log;
  std::unique_ptr<ws::Server> server;
  std::unique_ptr<framework::DdsParticipant> dds;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::set<std::string> registered_types, refused;

  // Written by the server thread (tracks, clients, subscriptions) and the DDS listener threads
  // (queues, counters): `mutex` guards them; it is held for copies only, never over a socket.
  mutable std::mutex mutex;
  std::map<std::string, std::unique_ptr<Track>> tracks;  // by topic
  std::map<std::uint32_t, Track*> by_channel;
  std::map<ws::ClientId, std::unique_ptr<Client>> clients;
  std::uint64_t clients_seen = 0;
  std::uint32_t next_channel = 1;

  std::mutex discovered_mutex;
  std::vector<record::KnownTopic> discovered;
  // The robot's channels (guarded by `mutex`, used on the joint-state reader's listener thread).
  Track* robot_description = nullptr;
  Track* joint_states = nullptr;
  Track* tf = nullptr;
  std::vector<std::uint8_t> description_bytes;
  std::unique_ptr<record::foxglove::RobotMessages> robot;  // the feed's copy: encodes here
  std::uint64_t robot_skipped = 0;

  // LogTime::kSim: the newest sample's log time, and what the clients were last told.
  std::atomic<std::uint64_t> sim_now{0};
  std::uint64_t time_sent = 0;
  std::chrono::steady_clock::time_point time_sent_at{};

  std::unique_ptr<detail::SwitchWorker> switches;
  std::unique_ptr<detail::WebFiles> web;
  // The types: opt.types and those the deployments describe on singularis/types (learned).
  std::unique_ptr<record::TypeCatalog> catalog;

  explicit Impl(BridgeOptions o) : opt(std::move(o)), log(opt.log ? *opt.log : std::cerr) {}

  // Queues a message to one client (under `mutex`).
  void queueTo(Client& c, std::uint32_t subscription, Track& t, std::uint64_t log_time, const std::uint8_t* data,
               std::size_t size) {
    bool dropped = false;
    Slot& s = c.queue.push(dropped);
    if (dropped) {
      const auto old = by_channel.find(s.channel);
      if (old != by_channel.end()) ++old->second->traffic.dropped;
    }
    s.subscription = subscription;
    s.channel = t.channel;
    s.log_time = log_time;
    s.bytes.assign(data, data + size);
  }

  // Queues a message to every client subscribed to `t` (under `mutex`); true if any. `received`:
  // when the bridge took it (ns), for the clients that asked for a rate.
  bool queueAll(Track& t, std::uint64_t log_time, std::uint64_t received, const std::uint8_t* data, std::size_t size) {
    bool any = false;
    for (auto& [id, c] : clients) {
      const auto sub = c->subscription_of.find(t.channel);
      if (sub == c->subscription_of.end()) continue;
      if (c->min_interval_ns > 0) {
        std::uint64_t& last = c->last_queued[t.channel];
        if (received >= last && received - last < c->min_interval_ns) continue;
        last = received;
      }
      queueTo(*c, sub->second, t, log_time, data, size);
      any = true;
    }
    return any;
  }

  bool subscribed(const Track* t) const {
    if (t == nullptr) return false;
    for (const auto& [id, c] : clients)
      if (c->subscription_of.count(t->channel) > 0) return true;
    return false;
  }

  // /joint_states and /tf from one joint-state sample (under `mutex`, on its listener thread).
  bool derive(const std::uint8_t* data, std::size_t size, std::uint64_t log_time, std::uint64_t received) {
    if (!subscribed(joint_states) && !subscribed(tf)) return false;
    int dof = 0;
    const double *q = nullptr, *qd = nullptr, *tau = nullptr;
    if (!opt.robot.decode(data, size, dof, q, qd, tau) || dof != robot->model().dof()) {
      if (robot_skipped++ == 0)
        log << "singularis bridge: warning: a sample of '" << opt.robot.joint_state_topic
            << "' is not a joint state of the robot '" << robot->model().name
            << "': /joint_states and /tf leave such samples out\n";
      return false;
    }
    robot->encode(log_time, dof, q, qd, tau);
    ++joint_states->traffic.received;
    ++tf->traffic.received;
    bool any = queueAll(*joint_states, log_time, received, robot->jointStates().data(), robot->jointStates().size());
    any |= queueAll(*tf, log_time, received, robot->tf().data(), robot->tf().size());
    return any;
  }

  // DDS discovery thread: queue; the server thread creates the reader.
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const std::optional<record::KnownTopic> t = record::discoveredTopic(info, opt.topics.filter);
    if (!t) return;
    {
      std::lock_guard<std::mutex> lock(discovered_mutex);
      discovered.push_back(*t);
    }
    if (server) server->wake();
  }

  // DDS listener thread: copy each sample into the queue of every client subscribed to it.
  void take(Track& t, fdds::DataReader& reader) {
    bool queued = false;
    const bool robot_source = robot != nullptr && t.topic == opt.robot.joint_state_topic;
    while (true) {
      fdds::LoanableSequence<record::RawSample> data;
      fdds::SampleInfoSeq infos;
      if (reader.take(data, infos, 256) != ReturnCode_t::RETCODE_OK) break;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (fdds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
          if (!infos[i].valid_data) continue;
          const record::RawSample& sample = data[i];
          ++t.traffic.received;
          const std::uint64_t received = toNs(infos[i].reception_timestamp);
          std::uint64_t log_time = received;
          if (opt.log_time == record::LogTime::kSim) {
            record::SampleStamp stamp;
            if (t.stamped && record::readSampleStamp(sample.bytes.data(), sample.bytes.size(), stamp)) {
              log_time = record::simLogTime(opt.log_time_epoch, stamp.time);
              if (log_time > sim_now.load(std::memory_order_relaxed)) sim_now.store(log_time);
            } else {
              log_time = std::max(sim_now.load(std::memory_order_relaxed), opt.log_time_epoch);
            }
          }
          queued |= queueAll(t, log_time, received, sample.bytes.data(), sample.bytes.size());
          if (robot_source) queued |= derive(sample.bytes.data(), sample.bytes.size(), log_time, received);
        }
      }
      reader.return_loan(data, infos);
    }
    if (queued) server->wake();
  }

  void problem(const std::string& topic, const std::string& what) {
    if (!refused.insert(topic).second) return;
    log << "singularis bridge: topic '" << topic << "': " << what << "\n";
  }

  static json channelJson(const Track& t) {
    return {{"id", t.channel},          {"topic", t.topic}, {"encoding", "cdr"},
            {"schemaName", t.dds_type}, {"schema", t.idl},  {"schemaEncoding", t.schema_encoding}};
  }

  // What a new client is sent (server thread): serverInfo and the advertisement of every channel,
  // made once and again only when a channel is added, so that a connection (an idle client's or
  // an attacker's) costs a copy, not a JSON encoding of every schema.
  std::string hello_info, hello_channels;

  void advertise(const Track& t) {
    hello_channels.clear();
    if (!server) return;
    const std::string msg = json{{"op", "advertise"}, {"channels", json::array({channelJson(t)})}}.dump();
    std::vector<ws::ClientId> ids;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [id, c] : clients) ids.push_back(id);
    }
    for (ws::ClientId id : ids) server->sendText(id, msg);
  }

  // A channel the bridge writes itself (no reader).
  Track* addDerived(const std::string& topic, const std::string& schema_name, const std::string& schema) {
    auto t = std::make_unique<Track>();
    t->owner = this;
    t->topic = topic;
    t->dds_type = schema_name;
    t->idl = schema;
    t->derived = true;
    t->schema_encoding = record::foxglove::kSchemaEncoding;
    t->traffic.topic = topic;
    t->traffic.dds_type = schema_name;
    Track* raw = t.get();
    {
      std::lock_guard<std::mutex> lock(mutex);
      t->channel = next_channel++;
      by_channel[t->channel] = raw;
      tracks.emplace(topic, std::move(t));
    }
    advertise(*raw);
    return raw;
  }

  // The robot's channels, once its joint-state topic is served.
  void addRobotChannels() {
    namespace fox = record::foxglove;
    robot_description = addDerived(fox::RobotChannels::kDescriptionTopic, fox::kStringType, fox::stringSchema());
    joint_states = addDerived(fox::RobotChannels::kJointStatesTopic, fox::kJointStateType, fox::jointStateSchema());
    tf = addDerived(fox::RobotChannels::kTfTopic, fox::kTfMessageType, fox::tfMessageSchema());
  }

  // Server thread (or the constructor): a reader for a topic; advertised to the clients.
  void addTopic(const record::KnownTopic& k) {
    if (tracks.count(k.name) > 0) {
      if (tracks[k.name]->derived) {
        problem(k.name + " (writer)", "a DDS writer on a topic the bridge derives itself: its samples are not served");
      } else if (tracks[k.name]->reliable && !k.reliable) {  // only with opt.reliable
        problem(k.name + " (writer)", "a best-effort writer appeared on a topic read with a reliable reader: its "
                                      "samples are not served");
      }
      return;
    }
    const framework::TopicType* type = nullptr;
    switch (catalog->lookup(k.dds_type, type)) {
      case record::TypeCatalog::Lookup::kKnown: break;
      case record::TypeCatalog::Lookup::kWaiting: {  // its description may still come: later
        std::lock_guard<std::mutex> lock(discovered_mutex);
        discovered.push_back(k);
        return;
      }
      case record::TypeCatalog::Lookup::kUnknown:
        problem(k.name, catalog->unknownReason(k.dds_type) + ": it is not served");
        return;
    }
    record::registerRawType(*participant, *type, registered_types);
    auto t = std::make_unique<Track>();
    t->owner = this;
    t->topic = k.name;
    t->dds_type = k.dds_type;
    t->idl = type->idl;
    t->reliable = opt.reliable && k.reliable;
    t->stamped = record::startsWithCycleStamp(type->idl, k.dds_type);
    t->traffic.topic = k.name;
    t->traffic.dds_type = k.dds_type;
    t->dds_topic = record::rawTopic(*participant, k.name, *type);  // (the type topic is the catalog's already)
    Track* raw = t.get();
    {
      std::lock_guard<std::mutex> lock(mutex);
      t->channel = next_channel++;
      by_channel[t->channel] = raw;
      tracks.emplace(k.name, std::move(t));
    }
    // The listener may run as soon as the reader exists: the track is in place by then.
    raw->reader = subscriber->create_datareader(
        raw->dds_topic, record::rawReaderQos(subscriber->get_default_datareader_qos(), raw->reliable), raw,
        fdds::StatusMask::data_available());
    if (raw->reader == nullptr) throw std::runtime_error("Fast DDS could not create a reader on '" + k.name + "'");
    advertise(*raw);
    if (robot != nullptr && joint_states == nullptr && k.name == opt.robot.joint_state_topic) addRobotChannels();
  }

  // The log time of a message the bridge sends on its own (the robot description).
  std::uint64_t nowLogTime() const {
    return opt.log_time == record::LogTime::kSim ? std::max(sim_now.load(), opt.log_time_epoch) : wallNs();
  }

  json serverInfo() const {
    json caps = json::array();
    if (opt.log_time == record::LogTime::kSim) caps.push_back("time");
    if (opt.switcher) caps.push_back("clientPublish");
    if (!opt.parameters.empty()) caps.push_back("parameters");
    json metadata = {{"domain", std::to_string(opt.domain)}};
    if (opt.log_time == record::LogTime::kSim) metadata["log_time_epoch_ns"] = std::to_string(opt.log_time_epoch);
    for (const auto& [k, v] : opt.metadata) metadata[k] = v;
    return {{"op", "serverInfo"},
            {"name", "singularis bridge"},
            {"capabilities", caps},
            {"supportedEncodings", opt.switcher ? json::array({"json"}) : json::array()},
            {"metadata", metadata}};
  }

  // getParameters / setParameters: the named ones (all when none is named).
  json parameterValues(const json& names, const json& id) const {
    json list = json::array();
    for (const Parameter& p : opt.parameters) {
      bool wanted = !names.is_array() || names.empty();
      if (!wanted)
        for (const json& n : names) wanted |= n.is_string() && n.get<std::string>() == p.name;
      if (wanted) list.push_back(parameterJson(p));
    }
    json out = {{"op", "parameterValues"}, {"parameters", list}};
    if (id.is_string()) out["id"] = id;
    return out;
  }

  void status(ws::ClientId id, int level, const std::string& message) {
    server->sendText(id, json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  // What a client's queue still holds is dropped (it closed, or the bridge ends). Under `mutex`.
  void dropQueued(Client& c) {
    while (!c.queue.empty()) {
      ++by_channel[c.queue.front().channel]->traffic.dropped;
      c.queue.pop();
    }
  }

  static bool isU32(const json& o, const char* key) {
    return o.contains(key) && o[key].is_number_unsigned() && o[key].get<std::uint64_t>() <= 0xFFFFFFFFu;
  }

  struct Handler : ws::Handler {
    Impl& m;
    explicit Handler(Impl& impl) : m(impl) {}
    std::optional<ws::HttpResponse> onHttp(const ws::HttpRequest& r) override { return m.web->answer(r); }
    void onOpen(ws::ClientId id) override {
      const std::uint64_t interval = rateInterval(m.server->target(id));
      {
        std::lock_guard<std::mutex> lock(m.mutex);
        auto c = std::make_unique<Client>(m.opt.queue_depth);
        c->min_interval_ns = interval;
        m.clients.emplace(id, std::move(c));
        ++m.clients_seen;
        if (m.hello_channels.empty()) {
          json channels = json::array();
          for (const auto& [name, t] : m.tracks) channels.push_back(channelJson(*t));
          m.hello_channels = json{{"op", "advertise"}, {"channels", channels}}.dump();
        }
      }
      if (m.hello_info.empty()) m.hello_info = m.serverInfo().dump();
      m.server->sendText(id, m.hello_info);
      m.server->sendText(id, m.hello_channels);
      if (m.opt.log_time == record::LogTime::kSim && m.sim_now.load() > 0) m.sendTime(id, m.sim_now.load());
    }
    void onClose(ws::ClientId id) override {
      std::lock_guard<std::mutex> lock(m.mutex);
      const auto it = m.clients.find(id);
      if (it == m.clients.end()) return;
      m.dropQueued(*it->second);
      m.clients.erase(it);
    }
    void onBinary(ws::ClientId id, const std::vector<std::uint8_t>& data) override {
      if (!m.opt.switcher) {
        m.status(id, 1, "this bridge has no clientPublish capability: binary messages are ignored");
        return;
      }
      if (data.size() < 5 || data[0] != kClientMessageData) {
        m.status(id, 2, "expected a client message: opcode 1, a channel id, the message");
        return;
      }
      std::uint32_t channel = 0;
      for (int b = 0; b < 4; ++b) channel |= std::uint32_t(data[1 + b]) << (8 * b);
      {
        std::lock_guard<std::mutex> lock(m.mutex);
        const auto it = m.clients.find(id);
        if (it == m.clients.end() || it->second->published.count(channel) == 0) {
          m.status(id, 2, "client message on channel " + std::to_string(channel) + ", which this client has not advertised");
          return;
        }
      }
      m.clientSwitch(id, std::string(data.begin() + 5, data.end()));
    }
    void onText(ws::ClientId id, const std::string& text) override {
      const json j = json::parse(text, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
        m.status(id, 2, "expected a JSON object with an \"op\"");
        return;
      }
      const std::string op = j["op"];
      std::vector<std::string> errors, replies;
      bool latched = false;
      {
        std::lock_guard<std::mutex> lock(m.mutex);
        Client& c = *m.clients.at(id);
        if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
          for (const json& s : j["subscriptions"]) {
            if (!s.is_object() || !isU32(s, "id") || !isU32(s, "channelId")) {
              errors.push_back("subscribe: each subscription needs \"id\" and \"channelId\", integers in [0, 2^32)");
              continue;
            }
            const std::uint32_t sub = s["id"], channel = s["channelId"];
            if (m.by_channel.count(channel) == 0) {
              errors.push_back("subscribe: no channel " + std::to_string(channel));
            } else if (c.channel_of.count(sub) > 0) {
              errors.push_back("subscribe: subscription id " + std::to_string(sub) + " is in use");
            } else if (c.subscription_of.count(channel) > 0) {
              errors.push_back("subscribe: already subscribed to channel " + std::to_string(channel));
            } else {
              c.subscription_of[channel] = sub;
              c.channel_of[sub] = channel;
            }
          }
        } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
          for (const json& s : j["subscriptionIds"]) {
            if (!s.is_number_unsigned() || s.get<std::uint64_t>() > 0xFFFFFFFFu) continue;
            const auto it = c.channel_of.find(s.get<std::uint32_t>());
            if (it == c.channel_of.end()) continue;
            c.subscription_of.erase(it->second);
            m.by_channel[it->second]->traffic.dropped += c.queue.clearChannel(it->second);
            c.channel_of.erase(it);
          }
        } else if (op == "advertise" && m.opt.switcher && j.contains("channels") && j["channels"].is_array()) {
          for (const json& ch : j["channels"]) {
            if (!ch.is_object() || !isU32(ch, "id") || !ch.contains("topic") || !ch["topic"].is_string()) {
              errors.push_back("advertise: each channel needs an \"id\" (integer in [0, 2^32)) and a \"topic\"");
              continue;
            }
            const std::string topic = ch["topic"];
            const std::string encoding = ch.contains("encoding") && ch["encoding"].is_string() ? ch["encoding"] : "";
            if (topic != kSwitchTopic || encoding != "json") {
              errors.push_back("advertise: this bridge takes client messages only on '" + std::string(kSwitchTopic) +
                               "' with encoding json (a switch request: {\"activate\": [NAMES]}), not '" + topic +
                               "' (" + encoding + ")");
              continue;
            }
            if (c.published.size() >= 16) {
              errors.push_back("advertise: at most 16 client channels");
              continue;
            }
            c.published[ch["id"].get<std::uint32_t>()] = topic;
          }
        } else if (op == "unadvertise" && j.contains("channelIds") && j["channelIds"].is_array()) {
          for (const json& ch : j["channelIds"])
            if (ch.is_number_unsigned() && ch.get<std::uint64_t>() <= 0xFFFFFFFFu) c.published.erase(ch.get<std::uint32_t>());
        } else if (op == "getParameters" && !m.opt.parameters.empty()) {
          replies.push_back(m.parameterValues(j.value("parameterNames", json::array()), j.value("id", json())).dump());
        } else if (op == "setParameters" && !m.opt.parameters.empty()) {
          errors.push_back("setParameters: the parameters are read only here (a deployment's parameters are set in "
                           "its file)");
          json names = json::array();
          if (j.contains("parameters") && j["parameters"].is_array())
            for (const json& p : j["parameters"])
              if (p.is_object() && p.contains("name")) names.push_back(p["name"]);
          if (j.contains("id") && j["id"].is_string()) replies.push_back(m.parameterValues(names, j["id"]).dump());
        } else {
          errors.push_back("unsupported operation '" + op + "'");
        }
        if (op == "subscribe")
          for (const json& s : j.value("subscriptions", json::array()))
            if (s.is_object() && isU32(s, "channelId") && m.robot_description != nullptr &&
                s["channelId"].get<std::uint32_t>() == m.robot_description->channel) {
              // /robot_description is latched: a new subscriber gets the URDF at once.
              const auto sub = c.subscription_of.find(m.robot_description->channel);
              if (sub != c.subscription_of.end()) {
                ++m.robot_description->traffic.received;
                m.queueTo(c, sub->second, *m.robot_description, m.nowLogTime(), m.description_bytes.data(),
                          m.description_bytes.size());
                latched = true;
              }
            }
      }
      for (const std::string& e : errors) m.status(id, 2, e);
      for (const std::string& r : replies) m.server->sendText(id, r);
      if (latched) m.server->wake();
    }
  };

  // A client's switch request (JSON), handed to the worker; the answer comes back as a status.
  void clientSwitch(ws::ClientId id, const std::string& text) {
    const json j = json::parse(text, nullptr, false);
    SwitchAsk ask;
    std::string error;
    if (j.is_discarded() || !j.is_object()) {
      error = "a switch request is a JSON object, e.g. {\"activate\": [\"dls\"]}";
    } else if (switchNames(j, "activate", ask.activate, error) && switchNames(j, "deactivate", ask.deactivate, error)) {
      if (ask.activate.empty()) error = "a switch request names the controller to activate: {\"activate\": [NAME]}";
      const json strictness = j.value("strictness", json(0));
      if (strictness.is_number_integer() && (strictness.get<std::int64_t>() == 0 || strictness.get<std::int64_t>() == 1))
        ask.best_effort = strictness.get<std::int64_t>() == 1;
      else if (strictness == "strict" || strictness == "best-effort")
        ask.best_effort = strictness == "best-effort";
      else
        error = "\"strictness\" is 0 (strict) or 1 (best effort)";
      const json timeout = j.value("timeout", json(2.0));
      if (timeout.is_number() && timeout.get<double>() > 0.0 && timeout.get<double>() <= 60.0)
        ask.timeout = timeout.get<double>();
      else if (!(timeout.is_number() && timeout.get<double>() == 0.0))
        error = "\"timeout\" is seconds in (0, 60]";
    }
    if (!error.empty()) {
      status(id, 2, "switch request refused: " + error);
      return;
    }
    ask.client = "ws client " + std::to_string(id);
    std::string names;
    for (const std::string& n : ask.activate) names += (names.empty() ? "" : ", ") + n;
    if (!switches->submit(id, ask)) {
      status(id, 2, "switch request refused: " + std::to_string(detail::SwitchWorker::kMaxQueued) +
                        " requests are already waiting");
      return;
    }
    log << "singularis bridge: " << ask.client << " asks to activate " << names << "\n";
    status(id, 0, "switch request sent: activate " + names);
  }

  void sendTime(ws::ClientId id, std::uint64_t t) {
    std::uint8_t frame[9];
    frame[0] = kTime;
    for (int b = 0; b < 8; ++b) frame[1 + b] = static_cast<std::uint8_t>(t >> (8 * b));
    server->send(id, ws::Opcode::kBinary, frame, sizeof frame);
  }

  // Server thread: the switch answers, and the time (at most every 20 ms of wall-clock time).
  void tick() {
    if (switches)
      for (auto& [id, a] : switches->takeAnswers()) {
        log << "singularis bridge: ws client " << id << ": " << a.message << "\n";
        status(id, a.done ? 0 : 2, a.message);
      }
    if (opt.log_time != record::LogTime::kSim) return;
    const std::uint64_t t = sim_now.load();
    const auto now = std::chrono::steady_clock::now();
    if (t == time_sent || now - time_sent_at < std::chrono::milliseconds(20)) return;
    time_sent = t;
    time_sent_at = now;
    std::vector<ws::ClientId> ids;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [id, c] : clients) ids.push_back(id);
    }
    for (ws::ClientId id : ids) sendTime(id, t);
  }

  // Messages queued and bytes not yet taken by the sockets, over all clients (server thread).
  std::size_t unsent() {
    std::size_t n = 0;
    std::vector<ws::ClientId> ids;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [id, c] : clients) {
        ids.push_back(id);
        if (!c->queue.empty()) ++n;
      }
    }
    for (ws::ClientId id : ids) n += server->pendingBytes(id);
    return n;
  }

  // Server thread: moves queued messages onto the clients' sockets while they take them.
  void drain(std::vector<std::uint8_t>& scratch) {
    std::vector<ws::ClientId> ids;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [id, c] : clients) ids.push_back(id);
    }
    for (ws::ClientId id : ids) {
      while (server->pendingBytes(id) < opt.socket_backlog) {
        std::uint8_t head[13];
        {
          std::lock_guard<std::mutex> lock(mutex);
          const auto it = clients.find(id);
          if (it == clients.end() || it->second->queue.empty()) break;
          Slot& s = it->second->queue.front();
          head[0] = kMessageData;
          for (int b = 0; b < 4; ++b) head[1 + b] = static_cast<std::uint8_t>(s.subscription >> (8 * b));
          for (int b = 0; b < 8; ++b) head[5 + b] = static_cast<std::uint8_t>(s.log_time >> (8 * b));
          std::swap(scratch, s.bytes);
          ++by_channel[s.channel]->traffic.sent;
          it->second->queue.pop();
        }
        server->sendBinary(id, head, sizeof head, scratch.data(), scratch.size());
      }
    }
  }
};

Bridge::Bridge(BridgeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& m = *impl_;
  if (m.opt.queue_depth == 0) m.opt.queue_depth = 1;
  m.web = std::make_unique<detail::WebFiles>(m.opt.web_root, m.opt.recording);
  ws::ServerOptions so = m.opt.limits;
  so.address = m.opt.address;
  so.port = m.opt.port;
  so.subprotocol = kSubprotocol;
  so.max_message = 64 * 1024;  // a client sends requests and switch requests only
  m.server = std::make_unique<ws::Server>(so);
  if (m.opt.robot.robot) {
    if (!m.opt.robot.decode) throw std::invalid_argument("BridgeOptions::robot: no decode function");
    m.robot = std::make_unique<record::foxglove::RobotMessages>(*m.opt.robot.robot);
    m.description_bytes = m.robot->description();
  }
  if (m.opt.switcher) m.switches = std::make_unique<detail::SwitchWorker>(m.opt.switcher, [&m] { m.server->wake(); });
  framework::ParticipantOptions po;
  po.name = "singularis/bridge";
  po.quick_discovery = true;
  po.listener = &m;
  po.properties = m.opt.participant_properties;
  m.dds = std::make_unique<framework::DdsParticipant>(m.opt.domain, po);
  m.participant = m.dds->get();
  m.subscriber = m.dds->subscriber();
  record::TypeCatalogOptions co;
  co.log = &m.log;
  co.who = "singularis bridge";
  m.catalog = std::make_unique<record::TypeCatalog>(m.opt.topics.types, co);
  m.catalog->learnFrom(*m.dds);
  for (const record::KnownTopic& t : m.opt.topics.known)
    if (m.opt.topics.filter.accepts(t.name)) m.addTopic(t);
}

Bridge::~Bridge() {
  Impl& m = *impl_;
  m.switches.reset();  // joins the worker (a switch under way finishes first)
  // Readers first (their listeners use the queues), then the participant.
  if (m.subscriber != nullptr)
    for (auto& [name, t] : m.tracks)
      if (t->reader != nullptr) m.subscriber->delete_datareader(t->reader);
  if (m.catalog) m.catalog->stop();
  m.dds.reset();
}

int Bridge::port() const { return impl_->server->port(); }

void Bridge::run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  Impl::Handler handler(m);
  std::vector<std::uint8_t> scratch;
  while (!stop.load()) {
    m.server->poll(handler, 20);
    std::vector<record::KnownTopic> fresh;
    {
      std::lock_guard<std::mutex> lock(m.discovered_mutex);
      fresh.swap(m.discovered);
    }
    for (const record::KnownTopic& t : fresh) m.addTopic(t);
    m.tick();
    m.drain(scratch);
  }
  // What is queued still goes out (up to 5 s); what cannot is counted as dropped.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < end && m.unsent() > 0) {
    m.server->poll(handler, 20);
    m.drain(scratch);
  }
  m.server->shutdown(handler, 1000);
  std::lock_guard<std::mutex> lock(m.mutex);
  for (auto& [id, c] : m.clients) m.dropQueued(*c);
}

BridgeSummary Bridge::summary() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  BridgeSummary s;
  s.clients = impl_->clients_seen;
  for (const auto& [name, t] : impl_->tracks) {
    s.topics.push_back(t->traffic);
    s.sent += t->traffic.sent;
    s.dropped += t->traffic.dropped;
  }
  return s;
}

std::string Bridge::formatSummary(const BridgeSummary& s) {
  return std::to_string(s.clients) + " client" + (s.clients == 1 ? "" : "s") + ", " + std::to_string(s.sent) +
         " messages sent, " + std::to_string(s.dropped) + " dropped";
}

std::string Bridge::formatTopics(const BridgeSummary& s) {
  std::ostringstream o;
  o << std::left << std::setw(28) << "topic" << std::setw(36) << "type" << std::right << std::setw(10) << "received"
    << std::setw(10) << "sent" << std::setw(10) << "dropped" << "\n";
  for (const TopicTraffic& t : s.topics)
    o << std::left << std::setw(28) << t.topic << std::setw(36) << t.dds_type << std::right << std::setw(10)
      << t.received << std::setw(10) << t.sent << std::setw(10) << t.dropped << "\n";
  return o.str();
}

}  // namespace singularis::bridge
