// CRC-32 against published check values, and byte-level layout of small files against bytes
// built by hand from the MCAP specification (plus two CRCs of the official conformance
// fixtures NoData and OneMessage).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "mcap_test_util.hpp"
#include "singularis/mcap/mcap.hpp"

namespace mcap = singularis::mcap;
using namespace mcap_test;

namespace {

std::uint32_t crc_of(const std::string& s) { return mcap::crc32(s.data(), s.size()); }

const Bytes kMagicBytes = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

}  // namespace

TEST(McapCrc32, KnownVectors) {
  EXPECT_EQ(crc_of("123456789"), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc_of(""), 0x00000000u);
  EXPECT_EQ(crc_of("a"), 0xE8B7BE43u);
  EXPECT_EQ(crc_of("abc"), 0x352441C2u);
  EXPECT_EQ(crc_of("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
  const std::vector<std::uint8_t> zeros(32, 0);
  EXPECT_EQ(mcap::crc32(zeros.data(), zeros.size()), 0x190A55ADu);
}

TEST(McapCrc32, ChainingAndAllLengthsMatchBitwiseDefinition) {
  std::mt19937 rng(42);
  Bytes data(3000);
  for (auto& b : data) b = std::uint8_t(rng());
  for (std::size_t n = 0; n < 70; ++n)
    ASSERT_EQ(mcap::crc32(data.data(), n), reference_crc32(data.data(), n)) << "length " << n;
  EXPECT_EQ(mcap::crc32(data.data(), data.size()), reference_crc32(data.data(), data.size()));
  for (std::size_t split : {0, 1, 7, 8, 9, 1000, 2999, 3000}) {
    const std::uint32_t first = mcap::crc32(data.data(), split);
    EXPECT_EQ(mcap::crc32(data.data() + split, data.size() - split, first),
              reference_crc32(data.data(), data.size()))
        << "split " << split;
  }
  mcap::Crc32 running;
  running.update(data.data(), 5);
  running.update(data.data() + 5, data.size() - 5);
  EXPECT_EQ(running.value(), reference_crc32(data.data(), data.size()));
}

// The smallest valid file: magic, Header("",""), DataEnd, Footer(0,0,crc), magic = 75 bytes.
// CRC values from the MCAP conformance fixture NoData.
TEST(McapBytes, NoDataFileMatchesSpecAndConformanceCrcs) {
  TempDir dir;
  const std::string path = dir.file("nodata.mcap");
  mcap::WriterOptions opt;
  opt.library = "";
  opt.use_chunks = false;
  opt.write_summary = false;
  {
    mcap::Writer w(path, opt);
    w.close();
  }
  Builder e;
  e.raw(kMagicBytes);
  e.u8(0x01).u64(8).str("").str("");
  e.u8(0x0F).u64(4).u32(3959079795u);
  e.u8(0x02).u64(20).u64(0).u64(0).u32(1875167664u);
  e.raw(kMagicBytes);
  const Bytes file = read_file(path);
  ASSERT_EQ(file.size(), 75u);
  EXPECT_EQ(file, e.b);

  mcap::Reader r(path);
  EXPECT_FALSE(r.has_summary());
  EXPECT_TRUE(r.status().complete()) << r.status().stop_reason;
  EXPECT_TRUE(r.check_data_crc());
  EXPECT_EQ(r.statistics().message_count, 0u);
}

// Schema + Channel + Message outside chunks, no summary: the conformance fixture OneMessage
// (190 bytes, data-section CRC 4213219615). Every other byte is built here from the spec.
TEST(McapBytes, OneMessageUnchunkedMatchesSpecLayout) {
  TempDir dir;
  const std::string path = dir.file("one.mcap");
  mcap::WriterOptions opt;
  opt.library = "";
  opt.use_chunks = false;
  opt.write_summary = false;
  {
    mcap::Writer w(path, opt);
    mcap::Schema s;
    s.name = "Example";
    s.encoding = "c";
    s.data = std::string("\x04\x05\x06", 3);
    EXPECT_EQ(w.add_schema(s), 1);
    EXPECT_EQ(w.add_channel(1, "example", "a", {{"foo", "bar"}}), 1);
    const std::uint8_t payload[] = {1, 2, 3};
    w.write(1, 10, 2, 1, payload, sizeof payload);
    w.close();
  }
  Builder e;
  e.raw(kMagicBytes);
  e.u8(0x01).u64(8).str("").str("");
  e.u8(0x03).u64(2 + 11 + 5 + 7).u16(1).str("Example").str("c").u32(3).u8(4).u8(5).u8(6);
  e.u8(0x04).u64(2 + 2 + 11 + 5 + 18).u16(1).u16(1).str("example").str("a").u32(14).str("foo").str("bar");
  e.u8(0x05).u64(2 + 4 + 8 + 8 + 3).u16(1).u32(10).u64(2).u64(1).u8(1).u8(2).u8(3);
  const std::size_t data_end_at = e.b.size();
  e.u8(0x0F).u64(4).u32(4213219615u);
  const std::size_t footer_at = e.b.size();
  e.u8(0x02).u64(20).u64(0).u64(0);
  e.u32(reference_crc32(e.b.data() + footer_at, e.b.size() - footer_at));
  e.raw(kMagicBytes);
  const Bytes file = read_file(path);
  ASSERT_EQ(file.size(), 190u);
  EXPECT_EQ(reference_crc32(file.data(), data_end_at), 4213219615u);
  EXPECT_EQ(file, e.b);

  mcap::Reader r(path);
  std::vector<std::uint32_t> seqs;
  r.for_each_message([&](const mcap::MessageView& v) {
    seqs.push_back(v.message.sequence);
    EXPECT_EQ(v.message.log_time, 2u);
    EXPECT_EQ(v.message.publish_time, 1u);
    EXPECT_EQ(v.channel->topic, "example");
    ASSERT_NE(v.schema, nullptr);
    EXPECT_EQ(v.schema->name, "Example");
    ASSERT_EQ(v.message.data_size, 3u);
    EXPECT_EQ(v.message.data[2], 3);
  });
  EXPECT_EQ(seqs, std::vector<std::uint32_t>{10});
}

// A chunked, uncompressed file with a summary, checked field by field at the byte level.
TEST(McapBytes, ChunkedFileLayoutAndSummaryOffsets) {
  TempDir dir;
  const std::string path = dir.file("tiny.mcap");
  mcap::WriterOptions opt;
  opt.profile = "singularis";
  opt.compression = mcap::Compression::None;
  const std::string idl = "module m { struct T { uint64 a; }; };";
  {
    mcap::Writer w(path, opt);
    const auto s = w.add_schema("m::T", "omgidl", idl);
    const auto c = w.add_channel(s, "/t", "cdr", {{"k", "v"}});
    const std::uint8_t p1[] = {0xAA, 0xBB};
    w.write(c, 0, 100, 90, p1, 2);
    w.write(c, 1, 300, 290, p1, 1);
    w.write(c, 2, 200, 190, p1, 0);
    w.add_metadata("info", {{"robot", "puma560"}});
    w.close();
  }
  const Bytes f = read_file(path);
  ASSERT_GT(f.size(), 100u);
  EXPECT_TRUE(std::equal(kMagicBytes.begin(), kMagicBytes.end(), f.begin()));
  EXPECT_TRUE(std::equal(kMagicBytes.begin(), kMagicBytes.end(), f.end() - 8));

  // Header: opcode 1, content = str("singularis") + str("singularis").
  EXPECT_EQ(f[8], 0x01);
  EXPECT_EQ(le64(f, 9), 4u + 10 + 4 + 10);
  const auto recs = walk_records(f);
  // Expected top-level sequence.
  std::vector<std::uint8_t> ops;
  for (const auto& r : recs) ops.push_back(r.opcode);
  // Metadata was written before the open chunk was flushed, so it precedes the chunk.
  const std::vector<std::uint8_t> expected_ops = {0x01, 0x0C, 0x06, 0x07, 0x0F, 0x03, 0x04, 0x0B,
                                                  0x08, 0x0D, 0x0E, 0x0E, 0x0E, 0x0E, 0x0E, 0x02};
  EXPECT_EQ(ops, expected_ops);
  ASSERT_EQ(recs.back().end() + 8, f.size());

  // Footer.
  const std::size_t footer = f.size() - 8 - 29;
  EXPECT_EQ(f[footer], 0x02);
  EXPECT_EQ(le64(f, footer + 1), 20u);
  const std::uint64_t summary_start = le64(f, footer + 9);
  const std::uint64_t summary_offset_start = le64(f, footer + 17);
  EXPECT_EQ(f[summary_start], 0x03);         // first summary group: Schema
  EXPECT_EQ(f[summary_offset_start], 0x0E);  // Summary Offset
  EXPECT_EQ(f[summary_start - 13], 0x0F);    // DataEnd right before the summary
  EXPECT_EQ(le32(f, footer + 25), reference_crc32(f.data() + summary_start, footer + 25 - summary_start));
  EXPECT_EQ(le32(f, std::size_t(summary_start - 13 + 9)), reference_crc32(f.data(), summary_start - 13));

  // Every Summary Offset points at a group of records that all carry its opcode.
  std::vector<std::uint8_t> groups;
  for (const auto& r : walk_records(f, summary_offset_start, footer)) {
    ASSERT_EQ(r.opcode, 0x0E);
    const std::uint8_t op = f[r.offset + 9];
    const std::uint64_t start = le64(f, r.offset + 10), length = le64(f, r.offset + 18);
    groups.push_back(op);
    const auto in_group = walk_records(f, start, start + length);
    ASSERT_FALSE(in_group.empty());
    EXPECT_EQ(in_group.back().end(), start + length);
    for (const auto& g : in_group) EXPECT_EQ(g.opcode, op);
  }
  EXPECT_EQ(groups, (std::vector<std::uint8_t>{0x03, 0x04, 0x0B, 0x08, 0x0D}));

  // Chunk record fields.
  const TopRecord& chunk = recs[2];
  std::size_t p = chunk.offset + 9;
  EXPECT_EQ(le64(f, p), 100u);      // message_start_time
  EXPECT_EQ(le64(f, p + 8), 300u);  // message_end_time
  const std::uint64_t usize = le64(f, p + 16);
  const std::uint32_t ucrc = le32(f, p + 24);
  EXPECT_EQ(le32(f, p + 28), 0u);  // compression "" (length 0)
  const std::uint64_t rlen = le64(f, p + 32);
  EXPECT_EQ(rlen, usize);
  const std::size_t rec0 = p + 40;
  EXPECT_EQ(rec0 + rlen, chunk.end());
  EXPECT_EQ(ucrc, reference_crc32(f.data() + rec0, rlen));
  // Inside: Schema, Channel, then 3 Messages.
  const Bytes inner(f.begin() + long(rec0), f.begin() + long(rec0 + rlen));
  const auto in = walk_records(inner, 0);
  ASSERT_EQ(in.size(), 5u);
  EXPECT_EQ(in[0].opcode, 0x03);
  EXPECT_EQ(in[1].opcode, 0x04);
  for (int i = 2; i < 5; ++i) EXPECT_EQ(in[i].opcode, 0x05);
  EXPECT_EQ(in[2].length, 22u + 2);
  EXPECT_EQ(in.back().end(), rlen);

  // Message Index: channel 1, entries sorted by log_time, offsets at the Message records.
  const TopRecord& mi = recs[3];
  EXPECT_EQ(mi.offset, chunk.end());
  EXPECT_EQ(le16(f, mi.offset + 9), 1u);
  EXPECT_EQ(le32(f, mi.offset + 11), 3u * 16);
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> expected_index = {
      {100, in[2].offset}, {200, in[4].offset}, {300, in[3].offset}};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(le64(f, mi.offset + 15 + 16 * i), expected_index[i].first);
    EXPECT_EQ(le64(f, mi.offset + 23 + 16 * i), expected_index[i].second);
  }

  // Chunk Index in the summary.
  const TopRecord& ci = recs[8];
  std::size_t q = ci.offset + 9;
  EXPECT_EQ(le64(f, q), 100u);
  EXPECT_EQ(le64(f, q + 8), 300u);
  EXPECT_EQ(le64(f, q + 16), chunk.offset);
  EXPECT_EQ(le64(f, q + 24), 9 + chunk.length);
  EXPECT_EQ(le32(f, q + 32), 10u);  // one (u16, u64) entry
  EXPECT_EQ(le16(f, q + 36), 1u);
  EXPECT_EQ(le64(f, q + 38), mi.offset);
  EXPECT_EQ(le64(f, q + 46), 9 + mi.length);  // message_index_length
  EXPECT_EQ(le32(f, q + 54), 0u);             // compression ""
  EXPECT_EQ(le64(f, q + 58), rlen);           // compressed_size
  EXPECT_EQ(le64(f, q + 66), usize);          // uncompressed_size

  // Statistics.
  const TopRecord& st = recs[7];
  std::size_t s = st.offset + 9;
  EXPECT_EQ(le64(f, s), 3u);        // message_count
  EXPECT_EQ(le16(f, s + 8), 1u);    // schema_count
  EXPECT_EQ(le32(f, s + 10), 1u);   // channel_count
  EXPECT_EQ(le32(f, s + 14), 0u);   // attachment_count
  EXPECT_EQ(le32(f, s + 18), 1u);   // metadata_count
  EXPECT_EQ(le32(f, s + 22), 1u);   // chunk_count
  EXPECT_EQ(le64(f, s + 26), 100u);
  EXPECT_EQ(le64(f, s + 34), 300u);
  EXPECT_EQ(le32(f, s + 42), 10u);
  EXPECT_EQ(le16(f, s + 46), 1u);
  EXPECT_EQ(le64(f, s + 48), 3u);

  // Metadata Index points at the Metadata record.
  const TopRecord& mdi = recs[9];
  EXPECT_EQ(le64(f, mdi.offset + 9), recs[1].offset);
  EXPECT_EQ(le64(f, mdi.offset + 17), 9 + recs[1].length);
}

TEST(McapBytes, CompressedChunksCarryTheFormatsMagic) {
  TempDir dir;
  for (auto [c, magic] : {std::pair{mcap::Compression::Lz4, 0x184D2204u},
                          std::pair{mcap::Compression::Zstd, 0xFD2FB528u}}) {
    const std::string path = dir.file("c.mcap");
    mcap::WriterOptions opt;
    opt.compression = c;
    {
      mcap::Writer w(path, opt);
      const auto ch = w.add_channel(0, "/x", "cdr");
      std::string payload(500, 'z');
      w.write(ch, 0, 1, 1, payload.data(), payload.size());
      w.close();
    }
    const Bytes f = read_file(path);
    const auto recs = walk_records(f);
    ASSERT_GE(recs.size(), 3u);
    ASSERT_EQ(recs[1].opcode, 0x06);
    const std::size_t p = recs[1].offset + 9;
    const std::uint32_t name_len = le32(f, p + 28);
    EXPECT_EQ(std::string(f.begin() + long(p + 32), f.begin() + long(p + 32 + name_len)),
              std::string(mcap::compression_name(c)));
    const std::size_t records = p + 32 + name_len + 8;
    EXPECT_EQ(le32(f, records), magic);
    EXPECT_LT(le64(f, p + 32 + name_len), le64(f, p + 16));  // compressed < uncompressed
  }
}
