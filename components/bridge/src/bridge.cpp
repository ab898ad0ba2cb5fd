#include "singularis/bridge/bridge.hpp"
#include "singularis/record/type_catalog.hpp"

#include "client_queue.hpp"

#include "singularis/framework/participant.hpp"
#include "singularis/record/raw_reader.hpp"
#include "singularis/record/raw_type.hpp"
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

std::uint64_t toNs(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::uint64_t>(t.seconds()) * 1000000000ULL + t.nanosec();
}

}  // namespace

struct Bridge::Impl : fdds::DomainParticipantListener {
  struct Track : fdds::DataReaderListener {
    Impl* owner = nullptr;
    std::uint32_t channel = 0;
    std::string topic, dds_type, idl;
    bool reliable = false;  // the reader's reliability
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
  // The types: opt.types and those the deployments describe on singularis/types (learned).
  std::unique_ptr<record::TypeCatalog> catalog;

  explicit Impl(BridgeOptions o) : opt(std::move(o)), log(opt.log ? *opt.log : std::cerr) {}

  // DDS discovery thread: queue; the server thread creates the reader.
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const std::optional<record::KnownTopic> t = record::discoveredTopic(info, opt.filter);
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
          for (auto& [id, c] : clients) {
            const auto sub = c->subscription_of.find(t.channel);
            if (sub == c->subscription_of.end()) continue;
            bool dropped = false;
            Slot& s = c->queue.push(dropped);
            if (dropped) {
              const auto old = by_channel.find(s.channel);
              if (old != by_channel.end()) ++old->second->traffic.dropped;
            }
            s.subscription = sub->second;
            s.channel = t.channel;
            s.log_time = toNs(infos[i].reception_timestamp);
            s.bytes.assign(sample.bytes.begin(), sample.bytes.end());
            queued = true;
          }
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
    return {{"id", t.channel},     {"topic", t.topic},           {"encoding", "cdr"},
            {"schemaName", t.dds_type}, {"schema", t.idl}, {"schemaEncoding", "omgidl"}};
  }

  // Server thread (or the constructor): a reader for a topic; advertised to the clients.
  void addTopic(const record::KnownTopic& k) {
    if (tracks.count(k.name) > 0) {
      if (tracks[k.name]->reliable && !k.reliable)  // only with opt.reliable
        problem(k.name + " (writer)", "a best-effort writer appeared on a topic read with a reliable reader: its "
                                      "samples are not served");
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
    if (server) {
      const std::string msg = json{{"op", "advertise"}, {"channels", json::array({channelJson(*raw)})}}.dump();
      std::vector<ws::ClientId> ids;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& [id, c] : clients) ids.push_back(id);
      }
      for (ws::ClientId id : ids) server->sendText(id, msg);
    }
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
    void onOpen(ws::ClientId id) override {
      json channels = json::array();
      {
        std::lock_guard<std::mutex> lock(m.mutex);
        m.clients.emplace(id, std::make_unique<Client>(m.opt.queue_depth));
        ++m.clients_seen;
        for (const auto& [name, t] : m.tracks) channels.push_back(channelJson(*t));
      }
      m.server->sendText(id, json{{"op", "serverInfo"},
                                  {"name", "singularis bridge"},
                                  {"capabilities", json::array()},
                                  {"supportedEncodings", json::array()},
                                  {"metadata", {{"domain", std::to_string(m.opt.domain)}}}}
                                 .dump());
      m.server->sendText(id, json{{"op", "advertise"}, {"channels", channels}}.dump());
    }
    void onClose(ws::ClientId id) override {
      std::lock_guard<std::mutex> lock(m.mutex);
      const auto it = m.clients.find(id);
      if (it == m.clients.end()) return;
      m.dropQueued(*it->second);
      m.clients.erase(it);
    }
    void onBinary(ws::ClientId id, const std::vector<std::uint8_t>&) override {
      m.status(id, 1, "this bridge has no clientPublish capability: binary messages are ignored");
    }
    void onText(ws::ClientId id, const std::string& text) override {
      const json j = json::parse(text, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
        m.status(id, 2, "expected a JSON object with an \"op\"");
        return;
      }
      const std::string op = j["op"];
      std::vector<std::string> errors;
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
        } else {
          errors.push_back("unsupported operation '" + op + "'");
        }
      }
      for (const std::string& e : errors) m.status(id, 2, e);
    }
  };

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
  ws::ServerOptions so;
  so.address = m.opt.address;
  so.port = m.opt.port;
  so.subprotocol = kSubprotocol;
  so.max_message = 64 * 1024;  // a client sends only subscribe and unsubscribe requests
  m.server = std::make_unique<ws::Server>(so);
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
  m.catalog = std::make_unique<record::TypeCatalog>(m.opt.types, co);
  m.catalog->learnFrom(*m.dds);
  for (const record::KnownTopic& t : m.opt.known)
    if (m.opt.filter.accepts(t.name)) m.addTopic(t);
}

Bridge::~Bridge() {
  Impl& m = *impl_;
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
