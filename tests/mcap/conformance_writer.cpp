// Writes MCAP files for the conformance test (run_conformance.py): two omgidl schemas, CDR
// payloads serialized by hand here (XCDR1 little-endian: encapsulation header 00 01 00 00, each
// primitive aligned to its size relative to the end of the header), with lz4, zstd and no
// compression, one unchunked file and one recovered from a truncated copy. Next to them it
// writes expected.json: every message's values as the reference decoder must report them.
//
// Usage: mcap_conformance_writer OUTPUT_DIR
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "singularis/mcap/mcap.hpp"

namespace mcap = singularis::mcap;
using nlohmann::json;

namespace {

const char* const kIdl = R"(module singularis {
  module msg {
    struct JointSample {
      uint64 stamp_ns;
      double q[6];
      string<32> label;
      int32 mode;
      sequence<float, 8> extra;
    };
    struct Status {
      uint8 level;
      uint16 code;
      uint32 count;
      int64 delta;
      float ratio;
      boolean ok;
      string text;
    };
  };
};
)";

class Cdr {
 public:
  Cdr() : b_{0x00, 0x01, 0x00, 0x00} {}  // CDR_LE encapsulation, options 0
  void align(std::size_t n) {
    while ((b_.size() - 4) % n != 0) b_.push_back(0);
  }
  template <typename T>
  void prim(T v) {
    align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // the host is little-endian (checked in main)
    b_.insert(b_.end(), raw, raw + sizeof(T));
  }
  void str(const std::string& s) {
    prim<std::uint32_t>(std::uint32_t(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  const std::vector<std::uint8_t>& bytes() const { return b_; }

 private:
  std::vector<std::uint8_t> b_;
};

struct Expected {
  json messages = json::array();
};

void write_joint(mcap::Writer& w, std::uint16_t ch, std::uint32_t seq, std::uint64_t t, json& out) {
  const std::uint64_t stamp = 1700000000000000000ull + std::uint64_t(seq) * 1000003ull;
  double q[6];
  for (int j = 0; j < 6; ++j) q[j] = std::sin(0.01 * seq + j) * (j + 1) + (j == 5 ? 1e-300 : 0.0);
  const std::string label = "joint-" + std::to_string(seq % 1000);
  const std::int32_t mode = std::int32_t(seq % 7) - 3;
  std::vector<float> extra;
  for (std::uint32_t k = 0; k < seq % 9 && k < 8; ++k) extra.push_back(0.1f * float(k) - 0.25f);
  Cdr c;
  c.prim<std::uint64_t>(stamp);
  for (double v : q) c.prim<double>(v);
  c.str(label);
  c.prim<std::int32_t>(mode);
  c.prim<std::uint32_t>(std::uint32_t(extra.size()));
  for (float v : extra) c.prim<float>(v);
  w.write(ch, seq, t, t - 1000, c.bytes().data(), c.bytes().size());
  json e;
  e["topic"] = "/joint_sample";
  e["sequence"] = seq;
  e["logTime"] = std::to_string(t);
  e["publishTime"] = std::to_string(t - 1000);
  e["message"] = {{"stamp_ns", std::to_string(stamp)},
                  {"q", std::vector<double>(q, q + 6)},
                  {"label", label},
                  {"mode", mode},
                  {"extra", std::vector<double>(extra.begin(), extra.end())}};
  out.push_back(e);
}

void write_status(mcap::Writer& w, std::uint16_t ch, std::uint32_t seq, std::uint64_t t, json& out) {
  const std::uint8_t level = std::uint8_t(seq % 251);
  const std::uint16_t code = std::uint16_t(40000 + seq);
  const std::uint32_t count = 3000000000u + seq;
  const std::int64_t delta = -9000000000000000000ll + std::int64_t(seq);
  const float ratio = 1.0f / float(seq + 3);
  const bool ok = seq % 2 == 0;
  const std::string text = seq % 5 == 0 ? "" : "status \"" + std::to_string(seq) + "\" ok";
  Cdr c;
  c.prim<std::uint8_t>(level);
  c.prim<std::uint16_t>(code);
  c.prim<std::uint32_t>(count);
  c.prim<std::int64_t>(delta);
  c.prim<float>(ratio);
  c.prim<std::uint8_t>(ok ? 1 : 0);
  c.str(text);
  w.write(ch, seq, t, t - 1000, c.bytes().data(), c.bytes().size());
  json e;
  e["topic"] = "/status";
  e["sequence"] = seq;
  e["logTime"] = std::to_string(t);
  e["publishTime"] = std::to_string(t - 1000);
  e["message"] = {{"level", level},   {"code", code},          {"count", count},
                  {"delta", std::to_string(delta)}, {"ratio", double(ratio)}, {"ok", ok},
                  {"text", text}};
  out.push_back(e);
}

json write_file(const std::string& path, const mcap::WriterOptions& opt, int n) {
  json messages = json::array();
  mcap::Writer w(path, opt);
  const auto s_joint = w.add_schema("singularis::msg::JointSample", "omgidl", kIdl);
  const auto joint = w.add_channel(s_joint, "/joint_sample", "cdr", {{"frame", "base"}});
  std::uint16_t status = 0;
  w.add_metadata("singularis", {{"deployment", "conformance"}, {"robot", "puma560"}});
  for (int i = 0; i < n; ++i) {
    const std::uint64_t t = 1000000000ull + std::uint64_t(i) * 1000000ull;
    if (i == n / 4) {
      const auto s_status = w.add_schema("singularis::msg::Status", "omgidl", kIdl);
      status = w.add_channel(s_status, "/status", "cdr");
    }
    if (status != 0 && i % 3 == 0) {
      write_status(w, status, std::uint32_t(i), t, messages);
    } else {
      write_joint(w, joint, std::uint32_t(i), t, messages);
    }
  }
  w.close();
  return messages;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: mcap_conformance_writer OUTPUT_DIR\n";
    return 2;
  }
  const std::uint16_t probe = 1;
  if (*reinterpret_cast<const std::uint8_t*>(&probe) != 1) {
    std::cerr << "this test serializes CDR with memcpy and needs a little-endian host\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    std::filesystem::create_directories(dir);
    json files = json::array();
    auto add = [&](const std::string& name, mcap::WriterOptions opt, int n) {
      json messages = write_file(dir + "/" + name, opt, n);
      files.push_back({{"file", name}, {"indexed", opt.use_chunks && opt.write_summary},
                       {"messages", messages}});
      return messages;
    };
    mcap::WriterOptions opt;
    opt.profile = "singularis";
    opt.chunk_size = 2048;
    opt.compression = mcap::Compression::None;
    add("none.mcap", opt, 300);
    opt.compression = mcap::Compression::Lz4;
    add("lz4.mcap", opt, 300);
    opt.compression = mcap::Compression::Zstd;
    const json zstd = add("zstd.mcap", opt, 300);
    opt.chunk_size = 1 << 20;
    add("zstd-one-chunk.mcap", opt, 300);
    mcap::WriterOptions flat = opt;
    flat.use_chunks = false;
    add("unchunked.mcap", flat, 100);

    // A copy of zstd.mcap cut at 60% (as a killed writer leaves it), then recovered.
    {
      std::ifstream in(dir + "/zstd.mcap", std::ios::binary);
      std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::ofstream cut(dir + "/cut.mcap", std::ios::binary | std::ios::trunc);
      cut.write(bytes.data(), std::streamsize(bytes.size() * 6 / 10));
    }
    const mcap::RecoverResult r = mcap::recover(dir + "/cut.mcap", dir + "/recovered.mcap");
    if (r.messages == 0 || r.messages >= zstd.size()) {
      std::cerr << "recover kept " << r.messages << " of " << zstd.size() << " messages\n";
      return 1;
    }
    json kept = json::array();
    for (std::size_t i = 0; i < r.messages; ++i) kept.push_back(zstd[i]);
    files.push_back({{"file", "recovered.mcap"}, {"indexed", true}, {"messages", kept}});

    std::ofstream out(dir + "/expected.json");
    out << json{{"files", files}}.dump(1) << "\n";
    std::cout << "wrote " << files.size() << " files to " << dir << "\n";
  } catch (const std::exception& e) {
    std::cerr << "mcap_conformance_writer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
