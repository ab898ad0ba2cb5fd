// Damaged input: truncation at many offsets (what a killed writer leaves), recover(), files that
// are not MCAP, and flipped bytes (chunk CRC, data-section CRC, summary CRC).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "mcap_test_util.hpp"
#include "singularis/mcap/mcap.hpp"

namespace mcap = singularis::mcap;
using namespace mcap_test;

namespace {

struct Msg {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time;
  Bytes data;
  bool operator==(const Msg& o) const {
    return channel == o.channel && sequence == o.sequence && log_time == o.log_time && data == o.data;
  }
};

std::vector<Msg> write_sample(const std::string& path, mcap::Compression c, int n,
                              std::uint64_t chunk_size = 1500) {
  mcap::WriterOptions opt;
  opt.compression = c;
  opt.chunk_size = chunk_size;
  mcap::Writer w(path, opt);
  const auto s = w.add_schema("m::A", "omgidl", "module m { struct A { uint64 x; }; };");
  const auto a = w.add_channel(s, "/a", "cdr");
  const auto b = w.add_channel(s, "/b", "cdr");
  w.add_metadata("run", {{"operator", "ci"}});
  std::vector<Msg> out;
  for (int i = 0; i < n; ++i) {
    Msg m{std::uint16_t(i % 3 ? a : b), std::uint32_t(i), 5000 + std::uint64_t(i) * 10, {}};
    m.data.resize(std::size_t(20 + (i * 7) % 60), std::uint8_t(i));
    w.write(m.channel, m.sequence, m.log_time, m.log_time, m.data.data(), m.data.size());
    out.push_back(std::move(m));
  }
  w.close();
  return out;
}

std::vector<Msg> read_msgs(mcap::Reader& r, mcap::ReadOrder order = mcap::ReadOrder::File) {
  std::vector<Msg> out;
  r.for_each_message([&](const mcap::MessageView& v) {
    out.push_back({v.message.channel_id, v.message.sequence, v.message.log_time,
                   Bytes(v.message.data, v.message.data + v.message.data_size)});
  }, order);
  return out;
}

}  // namespace

class McapTruncation : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(McapTruncation, ReadsExactlyTheCompleteChunksAndRecovers) {
  TempDir dir;
  const std::string full = dir.file("full.mcap");
  const std::vector<Msg> written = write_sample(full, GetParam(), 400);
  const Bytes bytes = read_file(full);

  // Facts from the intact file's bytes: chunk extents, messages per chunk (in write order),
  // and every top-level record boundary of the data section.
  mcap::Reader intact(full);
  ASSERT_TRUE(intact.has_summary());
  const auto& chunks = intact.chunk_indexes();
  ASSERT_GT(chunks.size(), 8u);
  std::vector<std::uint64_t> per_chunk;
  for (const auto& ci : chunks) {
    std::uint64_t n = 0;
    for (const auto& [ch, off] : ci.message_index_offsets) n += (le64(bytes, off + 1) - 6) / 16;
    per_chunk.push_back(n);
  }
  const std::uint64_t data_end_at = intact.footer()->summary_start - 13;
  std::vector<std::uint64_t> boundaries;  // ends of complete top-level records
  for (const auto& rec : walk_records(bytes, 8, data_end_at + 13)) boundaries.push_back(rec.end());

  std::set<std::uint64_t> cuts;
  for (std::uint64_t c = 0; c <= bytes.size(); c += 97) cuts.insert(c);
  const auto& last = chunks.back();
  for (std::uint64_t d : {0ul, 1ul, 9ul, 40ul, last.chunk_length / 2, last.chunk_length - 1, last.chunk_length})
    cuts.insert(last.chunk_start_offset + d);
  for (std::uint64_t c : {7ul, 8ul, 9ul, 30ul, data_end_at, data_end_at + 12, data_end_at + 13,
                          std::uint64_t(bytes.size() - 1)})
    cuts.insert(c);

  const std::string cut_path = dir.file("cut.mcap");
  const std::string fixed_path = dir.file("fixed.mcap");
  for (const std::uint64_t cut : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(cut) + " of " + std::to_string(bytes.size()));
    write_file(cut_path, bytes, cut);
    if (cut < 8) {
      try {
        mcap::Reader r(cut_path);
        ADD_FAILURE() << "a file shorter than the magic must not open";
      } catch (const mcap::Error& e) {
        EXPECT_EQ(e.offset(), 0u);
        EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos);
      }
      continue;
    }
    if (cut == bytes.size()) continue;
    std::uint64_t expected_n = 0;
    for (std::size_t i = 0; i < chunks.size(); ++i)
      if (chunks[i].chunk_start_offset + chunks[i].chunk_length <= cut) expected_n += per_chunk[i];
    std::uint64_t expected_end = 8;
    for (std::uint64_t b : boundaries)
      if (b <= cut) expected_end = b;

    mcap::Reader r(cut_path);
    EXPECT_FALSE(r.has_summary());
    const std::vector<Msg> got = read_msgs(r);
    ASSERT_EQ(got.size(), expected_n);
    EXPECT_TRUE(std::equal(got.begin(), got.end(), written.begin()));
    EXPECT_EQ(r.status().end_offset, expected_end);
    if (cut < data_end_at + 13) {
      EXPECT_FALSE(r.status().data_end_found);
      EXPECT_NE(r.status().stop_reason.find("offset " + std::to_string(expected_end)), std::string::npos)
          << r.status().stop_reason;
    } else {
      EXPECT_TRUE(r.status().data_end_found);
      EXPECT_TRUE(r.status().stop_reason.empty());
      EXPECT_FALSE(r.status().footer_found);
    }
    EXPECT_EQ(r.statistics().message_count, expected_n);

    const mcap::RecoverResult res = mcap::recover(cut_path, fixed_path);
    EXPECT_EQ(res.messages, expected_n);
    EXPECT_EQ(res.cut_offset, expected_end);
    EXPECT_EQ(res.input_size, cut);
    EXPECT_FALSE(res.input_complete);
    // Schema and Channel records live in the first chunk.
    EXPECT_EQ(res.channels, chunks[0].chunk_start_offset + chunks[0].chunk_length <= cut ? 2u : 0u);
    mcap::Reader fixed(fixed_path);
    EXPECT_TRUE(fixed.has_summary());
    EXPECT_TRUE(fixed.status().complete());
    EXPECT_TRUE(fixed.check_data_crc());
    EXPECT_EQ(fixed.statistics().message_count, expected_n);
    const std::vector<Msg> again = read_msgs(fixed, mcap::ReadOrder::LogTime);
    ASSERT_EQ(again.size(), expected_n);
    EXPECT_TRUE(std::equal(again.begin(), again.end(), written.begin()));
    if (expected_end > 30) {
      // The metadata record precedes the first chunk, so it survives every cut past it.
      ASSERT_EQ(fixed.metadata().size(), 1u);
      EXPECT_EQ(fixed.metadata()[0].metadata.at("operator"), "ci");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapTruncation,
                         ::testing::Values(mcap::Compression::None, mcap::Compression::Lz4,
                                           mcap::Compression::Zstd),
                         [](const auto& info) {
                           const auto name = mcap::compression_name(info.param);
                           return name.empty() ? std::string("none") : std::string(name);
                         });

TEST(McapDamage, NotAnMcapFileNamesOffsetZero) {
  TempDir dir;
  const std::string path = dir.file("notes.txt");
  write_file(path, Bytes{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '\n'});
  try {
    mcap::Reader r(path);
    FAIL() << "expected mcap::Error";
  } catch (const mcap::Error& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_EQ(e.file(), path);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": offset 0: not an MCAP file", 0), 0u) << what;
    EXPECT_NE(what.find("68 65 6C 6C 6F"), std::string::npos) << what;  // "hello"
  }
  write_file(path, Bytes{});
  EXPECT_THROW(mcap::Reader r(path), mcap::Error);
  EXPECT_THROW(mcap::Reader r(dir.file("missing.mcap")), mcap::Error);

  // Right magic, garbage after it: opens, reads nothing, says why.
  Bytes junk = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n', 0x05, 1, 0, 0, 0, 0, 0, 0, 0, 0};
  write_file(path, junk);
  mcap::Reader r(path);
  EXPECT_NE(r.status().stop_reason.find("expected the Header record"), std::string::npos)
      << r.status().stop_reason;
  EXPECT_EQ(r.statistics().message_count, 0u);
}

TEST(McapDamage, FlippedByteInAChunkNamesTheChunkAndCanBeSkipped) {
  TempDir dir;
  for (auto c : {mcap::Compression::None, mcap::Compression::Zstd, mcap::Compression::Lz4}) {
    SCOPED_TRACE(std::string("compression '") + std::string(mcap::compression_name(c)) + "'");
    const std::string path = dir.file("bad.mcap");
    const std::vector<Msg> written = write_sample(path, c, 300);
    Bytes bytes = read_file(path);
    mcap::ChunkIndex victim;
    std::uint64_t before = 0, in_victim = 0;
    {
      mcap::Reader r(path);
      ASSERT_GT(r.chunk_indexes().size(), 4u);
      victim = r.chunk_indexes()[3];
      for (std::size_t i = 0; i < 3; ++i)
        for (const auto& [ch, off] : r.chunk_indexes()[i].message_index_offsets)
          before += (le64(bytes, off + 1) - 6) / 16;
      for (const auto& [ch, off] : victim.message_index_offsets) in_victim += (le64(bytes, off + 1) - 6) / 16;
    }
    // A byte in the middle of the chunk's records.
    bytes[victim.chunk_start_offset + victim.chunk_length - victim.compressed_size / 2] ^= 0x5A;
    write_file(path, bytes);

    mcap::Reader r(path);  // summary is intact
    ASSERT_TRUE(r.has_summary());
    for (auto order : {mcap::ReadOrder::File, mcap::ReadOrder::LogTime}) {
      std::uint64_t seen = 0;
      try {
        r.for_each_message([&](const mcap::MessageView&) { ++seen; }, order);
        ADD_FAILURE() << "expected mcap::Error";
      } catch (const mcap::Error& e) {
        EXPECT_EQ(e.offset(), victim.chunk_start_offset);
        const std::string what = e.what();
        EXPECT_NE(what.find(": offset " + std::to_string(victim.chunk_start_offset) + ": bad chunk"),
                  std::string::npos) << what;
        if (c == mcap::Compression::None) {
          EXPECT_NE(what.find("CRC mismatch"), std::string::npos) << what;
        }
      }
      EXPECT_EQ(seen, before);  // both orders reach the bad chunk after the 3 good ones
    }

    mcap::ReadOptions skip;
    skip.skip_bad_chunks = true;
    mcap::Reader rs(path, skip);
    const std::vector<Msg> got = read_msgs(rs);
    ASSERT_EQ(got.size(), written.size() - in_victim);
    EXPECT_TRUE(std::equal(got.begin(), got.begin() + long(before), written.begin()));
    EXPECT_TRUE(std::equal(got.begin() + long(before), got.end(), written.begin() + long(before + in_victim)));
    ASSERT_EQ(rs.status().problems.size(), 2u);  // the chunk and the data-section CRC
    EXPECT_EQ(rs.status().problems[0].offset, victim.chunk_start_offset);
    EXPECT_NE(rs.status().problems[1].what.find("data section CRC mismatch"), std::string::npos);
    EXPECT_FALSE(rs.check_data_crc());

    // The linear scan (what recover() uses) throws on open without skip, with the offset.
    mcap::ReadOptions scan;
    scan.ignore_summary = true;
    try {
      mcap::Reader bad(path, scan);
      ADD_FAILURE() << "expected mcap::Error";
    } catch (const mcap::Error& e) {
      EXPECT_EQ(e.offset(), victim.chunk_start_offset);
    }
    const auto res = mcap::recover(path, dir.file("fixed.mcap"));
    EXPECT_EQ(res.messages, written.size() - in_victim);
    ASSERT_FALSE(res.problems.empty());
    EXPECT_EQ(res.problems[0].offset, victim.chunk_start_offset);
    EXPECT_TRUE(res.input_complete);
  }
}

TEST(McapDamage, FlippedByteInTheSummaryFailsTheSummaryCrc) {
  TempDir dir;
  const std::string path = dir.file("sum.mcap");
  write_sample(path, mcap::Compression::Zstd, 50);
  Bytes bytes = read_file(path);
  const std::size_t footer = bytes.size() - 37;
  const std::uint64_t summary_start = le64(bytes, footer + 9);
  bytes[summary_start + 20] ^= 0x01;
  write_file(path, bytes);
  try {
    mcap::Reader r(path);
    FAIL() << "expected mcap::Error";
  } catch (const mcap::Error& e) {
    EXPECT_EQ(e.offset(), summary_start);
    EXPECT_NE(std::string(e.what()).find("summary CRC mismatch"), std::string::npos) << e.what();
  }
  // recover() ignores the summary and rebuilds it.
  const auto res = mcap::recover(path, dir.file("fixed.mcap"));
  EXPECT_EQ(res.messages, 50u);
  mcap::Reader fixed(dir.file("fixed.mcap"));
  EXPECT_EQ(fixed.statistics().message_count, 50u);
}
