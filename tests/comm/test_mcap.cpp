// MCAP files (backend/comm/mcap.h): the CRC, the record framing, the summary
// and indexes read back by a small reader of this test's own (written from
// the specification, independent of the writer), atomic naming, and an LCM
// log of sample messages exported as MCAP (skipped events counted).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/comm/json.h"
#include "backend/comm/log.h"
#include "backend/comm/mcap.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {

std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = std::filesystem::temp_directory_path() /
           ("s2c_mcap_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// ---- a small MCAP reader: every check throws std::runtime_error ------------

struct Cursor {
  const std::string& b;
  size_t at, end;
  void need(size_t n) const {
    if (at + n > end) throw std::runtime_error("read past a record at " + std::to_string(at));
  }
  uint64_t uint(size_t n) {
    need(n);
    uint64_t v = 0;
    for (size_t i = 0; i < n; ++i) v |= uint64_t(uint8_t(b[at + i])) << (8 * i);
    at += n;
    return v;
  }
  uint8_t u8() { return uint8_t(uint(1)); }
  uint16_t u16() { return uint16_t(uint(2)); }
  uint32_t u32() { return uint32_t(uint(4)); }
  uint64_t u64() { return uint(8); }
  std::string bytes(size_t n) {
    need(n);
    std::string s = b.substr(at, n);
    at += n;
    return s;
  }
  std::string str() { return bytes(u32()); }
  std::map<std::string, std::string> str_map() {
    const size_t len = u32(), stop = at + len;
    std::map<std::string, std::string> m;
    while (at < stop) {
      std::string k = str();
      m[k] = str();
    }
    if (at != stop) throw std::runtime_error("map overruns its length");
    return m;
  }
  std::map<uint16_t, uint64_t> id_map() {
    const size_t len = u32(), stop = at + len;
    std::map<uint16_t, uint64_t> m;
    while (at < stop) {
      uint16_t k = u16();
      m[k] = u64();
    }
    if (at != stop) throw std::runtime_error("map overruns its length");
    return m;
  }
};

struct Record {
  uint8_t op;
  size_t offset, length;  // offset of the opcode; length of the whole record
  std::string body;
};

// Records from `at` to `end` (exactly).
std::vector<Record> records(const std::string& b, size_t at, size_t end) {
  std::vector<Record> out;
  while (at < end) {
    Cursor c{b, at, end};
    const uint8_t op = c.u8();
    const uint64_t len = c.u64();
    out.push_back({op, at, size_t(9 + len), c.bytes(len)});
    at += 9 + len;
  }
  if (at != end) throw std::runtime_error("records overrun their section");
  return out;
}

struct Message {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time, publish_time;
  std::string data;
};
Message parse_message(const std::string& body) {
  Cursor c{body, 0, body.size()};
  Message m;
  m.channel = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.bytes(body.size() - c.at);
  return m;
}

struct Schema {
  std::string name, encoding, data;
};
struct Channel {
  uint16_t schema;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
};

struct File {
  std::string profile, library;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  uint64_t message_count = 0, first = 0, last = 0;
  uint32_t chunk_count = 0, metadata_count = 0, channel_count = 0;
  uint16_t schema_count = 0;
  std::map<uint16_t, uint64_t> channel_counts;
  std::vector<Message> by_index;  // every message, found through the chunk and message indexes
  std::map<std::string, std::map<std::string, std::string>> metadata;  // through the metadata indexes
  size_t chunk_index_records = 0;
};

// Reads `path` the way an indexed reader does: footer, summary (CRC checked),
// summary offsets, then every chunk through its index (chunk CRC checked, each
// message index entry pointing at a message of its channel and time), and the
// data section's CRC.
File read_indexed(const std::string& path) {
  const std::string b = read_file(path);
  const std::string magic(kMcapMagic);
  if (b.size() < 2 * 8 + 29 || b.compare(0, 8, magic) != 0 || b.compare(b.size() - 8, 8, magic) != 0)
    throw std::runtime_error("no MCAP magic at both ends");
  File f;
  {
    auto first = records(b, 8, 8 + 9 + Cursor{b, 9, b.size()}.u64());
    if (first.size() != 1 || first[0].op != mcap_op::kHeader) throw std::runtime_error("no header record");
    Cursor h{first[0].body, 0, first[0].body.size()};
    f.profile = h.str();
    f.library = h.str();
  }
  const size_t footer_at = b.size() - 8 - 29;
  Cursor fc{b, footer_at, b.size() - 8};
  if (fc.u8() != mcap_op::kFooter || fc.u64() != 20) throw std::runtime_error("no footer record");
  const uint64_t summary_start = fc.u64(), offsets_start = fc.u64(), summary_crc = fc.u32();
  if (mcap_crc32(std::string_view(b).substr(summary_start, footer_at + 1 + 8 + 16 - summary_start)) != summary_crc)
    throw std::runtime_error("summary CRC mismatch");

  // Data End right before the summary: the CRC of everything before it.
  {
    Cursor d{b, summary_start - 13, summary_start};
    if (d.u8() != mcap_op::kDataEnd || d.u64() != 4) throw std::runtime_error("no data end before the summary");
    if (d.u32() != mcap_crc32(std::string_view(b).substr(0, summary_start - 13)))
      throw std::runtime_error("data section CRC mismatch");
  }

  auto summary = records(b, summary_start, offsets_start);
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> groups;  // opcode -> (start, length) from the records
  for (const auto& r : summary) {
    auto& g = groups[r.op];
    if (g.second == 0) g.first = r.offset;
    if (g.first + g.second != r.offset) throw std::runtime_error("summary records of one opcode are not grouped");
    g.second += r.length;
  }
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> offsets;
  for (const auto& r : records(b, offsets_start, footer_at)) {
    if (r.op != mcap_op::kSummaryOffset) throw std::runtime_error("not a summary offset record");
    Cursor c{r.body, 0, r.body.size()};
    const uint8_t op = c.u8();
    const uint64_t start = c.u64();
    offsets[op] = {start, c.u64()};
  }
  if (offsets != groups) throw std::runtime_error("summary offsets do not match the groups");

  for (const auto& r : summary) {
    Cursor c{r.body, 0, r.body.size()};
    if (r.op == mcap_op::kSchema) {
      const uint16_t id = c.u16();
      Schema s;
      s.name = c.str();
      s.encoding = c.str();
      s.data = c.str();
      f.schemas[id] = s;
    } else if (r.op == mcap_op::kChannel) {
      const uint16_t id = c.u16();
      Channel ch;
      ch.schema = c.u16();
      ch.topic = c.str();
      ch.encoding = c.str();
      ch.metadata = c.str_map();
      f.channels[id] = ch;
    } else if (r.op == mcap_op::kStatistics) {
      f.message_count = c.u64();
      f.schema_count = c.u16();
      f.channel_count = c.u32();
      if (c.u32() != 0) throw std::runtime_error("attachments counted");
      f.metadata_count = c.u32();
      f.chunk_count = c.u32();
      f.first = c.u64();
      f.last = c.u64();
      f.channel_counts = c.id_map();
    } else if (r.op == mcap_op::kChunkIndex) {
      ++f.chunk_index_records;
      const uint64_t start = c.u64(), end = c.u64(), chunk_at = c.u64(), chunk_len = c.u64();
      const auto index_offsets = c.id_map();
      const uint64_t index_len = c.u64();
      const std::string compression = c.str();
      const uint64_t compressed = c.u64(), uncompressed = c.u64();
      if (compression != "" || compressed != uncompressed) throw std::runtime_error("compressed chunk");
      auto chunk = records(b, chunk_at, chunk_at + chunk_len);
      if (chunk.size() != 1 || chunk[0].op != mcap_op::kChunk) throw std::runtime_error("no chunk at its offset");
      Cursor cc{chunk[0].body, 0, chunk[0].body.size()};
      if (cc.u64() != start || cc.u64() != end || cc.u64() != uncompressed) throw std::runtime_error("chunk header");
      const uint32_t crc = cc.u32();
      if (cc.str() != "") throw std::runtime_error("chunk compression");
      const std::string inner = cc.bytes(cc.u64());
      if (inner.size() != uncompressed || mcap_crc32(inner) != crc) throw std::runtime_error("chunk CRC mismatch");
      auto inner_records = records(inner, 0, inner.size());
      std::map<size_t, const Record*> at;
      for (const auto& ir : inner_records) at[ir.offset] = &ir;
      // The message indexes follow the chunk, index_len bytes in all.
      auto idx = records(b, chunk_at + chunk_len, chunk_at + chunk_len + index_len);
      if (idx.size() != index_offsets.size()) throw std::runtime_error("message index count");
      size_t k = 0;
      for (const auto& [ch, off] : index_offsets) {
        if (idx[k].offset != off || idx[k].op != mcap_op::kMessageIndex)
          throw std::runtime_error("message index offset");
        Cursor mc{idx[k].body, 0, idx[k].body.size()};
        if (mc.u16() != ch) throw std::runtime_error("message index channel");
        const size_t n = mc.u32() / 16;
        uint64_t prev = 0;
        for (size_t i = 0; i < n; ++i) {
          const uint64_t t = mc.u64(), o = mc.u64();
          if (t < prev) throw std::runtime_error("message index not in time order");
          prev = t;
          auto it = at.find(o);
          if (it == at.end() || it->second->op != mcap_op::kMessage) throw std::runtime_error("index entry misses");
          Message m = parse_message(it->second->body);
          if (m.channel != ch || m.log_time != t || t < start || t > end) throw std::runtime_error("index entry");
          f.by_index.push_back(m);
        }
        ++k;
      }
    } else if (r.op == mcap_op::kMetadataIndex) {
      const uint64_t at = c.u64(), len = c.u64();
      const std::string name = c.str();
      auto m = records(b, at, at + len);
      if (m.size() != 1 || m[0].op != mcap_op::kMetadata) throw std::runtime_error("no metadata at its offset");
      Cursor mc{m[0].body, 0, m[0].body.size()};
      if (mc.str() != name) throw std::runtime_error("metadata name");
      f.metadata[name] = mc.str_map();
    }
  }
  return f;
}

// Reads `path` front to back (the way a stream reader does): every record in
// order, chunks opened; returns the messages in file order.
std::vector<Message> read_stream(const std::string& path, std::vector<uint8_t>* opcodes = nullptr) {
  const std::string b = read_file(path);
  std::vector<Message> out;
  for (const auto& r : records(b, 8, b.size() - 8)) {
    if (opcodes) opcodes->push_back(r.op);
    if (r.op == mcap_op::kMessage) out.push_back(parse_message(r.body));
    if (r.op != mcap_op::kChunk) continue;
    Cursor c{r.body, 0, r.body.size()};
    (void)c.bytes(8 + 8 + 8 + 4);  // times, size, CRC
    (void)c.str();                 // compression
    const std::string inner = c.bytes(c.u64());
    for (const auto& ir : records(inner, 0, inner.size()))
      if (ir.op == mcap_op::kMessage) out.push_back(parse_message(ir.body));
  }
  return out;
}

}  // namespace

TEST(Mcap, Crc32IsTheIsoHdlcOneAndContinues) {
  EXPECT_EQ(mcap_crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(mcap_crc32(""), 0u);
  EXPECT_EQ(mcap_crc32("6789", mcap_crc32("12345")), 0xCBF43926u);
}

// The smallest file, byte by byte: magic, Header, Data End, a summary of one
// Statistics record, its Summary Offset, Footer, magic.
TEST(Mcap, AnEmptyFileIsFramedAsTheSpecificationSays) {
  const auto path = (temp_dir() / "empty.mcap").string();
  {
    McapWriter w(path, {.profile = "", .library = "s2c test"});
    w.finish();
  }
  const std::string b = read_file(path);
  Cursor c{b, 0, b.size()};
  EXPECT_EQ(c.bytes(8), std::string(kMcapMagic));
  EXPECT_EQ(c.u8(), mcap_op::kHeader);
  EXPECT_EQ(c.u64(), 4u + 0 + 4 + 8);
  EXPECT_EQ(c.str(), "");
  EXPECT_EQ(c.str(), "s2c test");
  const size_t data_end = c.at;
  EXPECT_EQ(c.u8(), mcap_op::kDataEnd);
  EXPECT_EQ(c.u64(), 4u);
  EXPECT_EQ(c.u32(), mcap_crc32(std::string_view(b).substr(0, data_end)));
  const size_t summary = c.at;
  EXPECT_EQ(c.u8(), mcap_op::kStatistics);
  const uint64_t stats_len = c.u64();
  EXPECT_EQ(stats_len, 8u + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4);
  EXPECT_EQ(c.bytes(stats_len), std::string(stats_len, '\0'));  // nothing counted, empty map
  const size_t offsets = c.at;
  EXPECT_EQ(c.u8(), mcap_op::kSummaryOffset);
  EXPECT_EQ(c.u64(), 17u);
  EXPECT_EQ(c.u8(), mcap_op::kStatistics);
  EXPECT_EQ(c.u64(), summary);
  EXPECT_EQ(c.u64(), 9 + stats_len);
  const size_t footer = c.at;
  EXPECT_EQ(c.u8(), mcap_op::kFooter);
  EXPECT_EQ(c.u64(), 20u);
  EXPECT_EQ(c.u64(), summary);
  EXPECT_EQ(c.u64(), offsets);
  EXPECT_EQ(c.u32(), mcap_crc32(std::string_view(b).substr(summary, footer + 25 - summary)));
  EXPECT_EQ(c.bytes(8), std::string(kMcapMagic));
  EXPECT_EQ(c.at, b.size());
  EXPECT_NO_THROW(read_indexed(path));
}

// Messages over several chunks (small chunk size), out of time order inside a
// chunk, two schemas, three channels (one without a schema), metadata: the
// summary and the indexes give back exactly what was written.
TEST(Mcap, SummaryAndIndexesRoundTrip) {
  const auto path = (temp_dir() / "sub" / "many.mcap").string();  // parent folders made
  std::vector<Message> written;
  {
    McapWriter w(path, {.profile = "x-test", .library = "s2c test", .chunk_bytes = 300});
    const uint16_t s1 = w.add_schema("a_t", "jsonschema", R"({"type":"object"})");
    const uint16_t s2 = w.add_schema("b_t", "jsonschema", R"({"type":"array"})");
    EXPECT_EQ(s1, 1);
    EXPECT_EQ(s2, 2);
    const uint16_t c0 = w.add_channel(s1, "A", "json", {{"k", "v"}, {"lcm_type", "a_t"}});
    const uint16_t c1 = w.add_channel(s2, "B", "json");
    const uint16_t c2 = w.add_channel(0, "RAW", "octets");
    EXPECT_EQ(c0, 0);
    EXPECT_EQ(c1, 1);
    EXPECT_EQ(c2, 2);
    w.add_metadata("first", {{"a", "1"}});
    for (uint32_t i = 0; i < 40; ++i) {
      const uint16_t ch = uint16_t(i % 3);
      // Every fourth message is 1.5 us earlier than the one before it.
      const uint64_t t = 1'000'000 + 1000 * i - (i % 4 == 3 ? 2500 : 0);
      const std::string data = ch == 2 ? std::string("\x00\x01\xff", 3) : "{\"i\":" + std::to_string(i) + "}";
      w.add_message(ch, t, t + 7, data, i);
      written.push_back({ch, i, t, t + 7, data});
    }
    w.add_metadata("second", {{"b", "2"}, {"empty", ""}});
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(std::filesystem::exists(w.temp_path()));
    w.finish();
    EXPECT_FALSE(std::filesystem::exists(w.temp_path()));
  }
  File f;
  ASSERT_NO_THROW(f = read_indexed(path));
  EXPECT_EQ(f.profile, "x-test");
  EXPECT_EQ(f.library, "s2c test");
  ASSERT_EQ(f.schemas.size(), 2u);
  EXPECT_EQ(f.schemas[2].name, "b_t");
  EXPECT_EQ(f.schemas[2].data, R"({"type":"array"})");
  ASSERT_EQ(f.channels.size(), 3u);
  EXPECT_EQ(f.channels[0].topic, "A");
  EXPECT_EQ(f.channels[0].metadata.at("k"), "v");
  EXPECT_EQ(f.channels[1].schema, 2);
  EXPECT_EQ(f.channels[2].schema, 0);
  EXPECT_EQ(f.channels[2].encoding, "octets");
  EXPECT_EQ(f.message_count, 40u);
  EXPECT_EQ(f.schema_count, 2);
  EXPECT_EQ(f.channel_count, 3u);
  EXPECT_EQ(f.metadata_count, 2u);
  EXPECT_GT(f.chunk_count, 3u);
  EXPECT_EQ(f.chunk_index_records, f.chunk_count);
  EXPECT_EQ(f.first, 1'000'000u);
  EXPECT_EQ(f.last, 1'000'000u + 38'000);  // message 39 is 2.5 us early
  EXPECT_EQ(f.channel_counts, (std::map<uint16_t, uint64_t>{{0, 14}, {1, 13}, {2, 13}}));
  EXPECT_EQ(f.metadata.at("first").at("a"), "1");
  EXPECT_EQ(f.metadata.at("second").at("empty"), "");
  // Every message exactly once through the indexes.
  ASSERT_EQ(f.by_index.size(), written.size());
  auto key = [](const Message& m) { return std::to_string(m.sequence); };
  std::map<std::string, const Message*> got;
  for (const auto& m : f.by_index) got[key(m)] = &m;
  for (const auto& w : written) {
    ASSERT_TRUE(got.count(key(w))) << w.sequence;
    const Message& g = *got[key(w)];
    EXPECT_EQ(g.channel, w.channel);
    EXPECT_EQ(g.log_time, w.log_time);
    EXPECT_EQ(g.publish_time, w.publish_time);
    EXPECT_EQ(g.data, w.data);
  }
  // Front to back: the same messages in the order written; schemas and
  // channels come before the first message, no metadata inside a chunk.
  std::vector<uint8_t> ops;
  auto stream = read_stream(path, &ops);
  ASSERT_EQ(stream.size(), written.size());
  for (size_t i = 0; i < stream.size(); ++i) EXPECT_EQ(stream[i].sequence, written[i].sequence);
  EXPECT_EQ(ops.front(), mcap_op::kHeader);
  EXPECT_EQ(ops.back(), mcap_op::kFooter);
}

TEST(Mcap, AWriterDestroyedUnfinishedLeavesNoFile) {
  const auto d = temp_dir();
  const auto path = (d / "gone.mcap").string();
  std::string tmp;
  {
    McapWriter w(path);
    tmp = w.temp_path();
    const uint16_t c = w.add_channel(0, "X", "octets");
    w.add_message(c, 1, 1, "abc");
    EXPECT_TRUE(std::filesystem::exists(tmp));
  }
  EXPECT_FALSE(std::filesystem::exists(tmp));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(d));
}

TEST(Mcap, UnknownIdsAreRefused) {
  McapWriter w((temp_dir() / "ids.mcap").string());
  EXPECT_THROW(w.add_channel(1, "X", "json"), std::invalid_argument);
  EXPECT_THROW(w.add_message(0, 1, 1, "{}"), std::invalid_argument);
  const uint16_t s = w.add_schema("t", "jsonschema", "{}");
  const uint16_t c = w.add_channel(s, "X", "json");
  EXPECT_THROW(w.add_message(uint16_t(c + 1), 1, 1, "{}"), std::invalid_argument);
  EXPECT_NO_THROW(w.add_message(c, 1, 1, "{}"));
}

TEST(Mcap, CannotCreateNamesThePath) {
  const auto d = temp_dir();
  const auto blocker = d / "file";
  { std::ofstream(blocker) << "x"; }
  try {
    McapWriter w((blocker / "inside.mcap").string());
    FAIL() << "created a file under a file";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(blocker.string()), std::string::npos) << e.what();
  }
}

// An LCM log of every sample type, an event of no s2c type, a truncated
// message, a message of another type on a known channel and one with a time
// before 1970: the MCAP holds one message per good event with the log's
// times and to_json's payload, one schema per type (json_schema), and the
// skipped events are counted in the result and the s2c.export metadata.
TEST(Mcap, AnLcmLogExportsAsJsonMessages) {
  const auto d = temp_dir();
  const std::string log = (d / "round_3.lcmlog").string(), out = (d / "out" / "round_3.mcap").string();
  const int64_t t0 = 1'717'171'717'000'000;
  {
    LogWriter w(log);
    w.write(channel::kTrialState, t0, sample_trial_state());
    w.write(channel::kRoundEvent, t0 + 10, sample_round_event());
    w.write(channel::kConsoleStatus, t0 + 20, sample_console_status());
    w.write(channel::kOperatorCmd, t0 + 30, sample_operator_cmd());
    w.write(channel::kRobotState, t0 + 40, sample_robot_state());
    w.write(channel::kRobotCmd, t0 + 50, sample_robot_cmd());
    w.write(channel::kTrackerPose, t0 + 60, sample_tracker_pose());
    w.write(channel::kTrackerPose, t0 + 55, sample_tracker_pose());  // earlier than the one before
    w.write("OTHER_POSE", t0 + 70, sample_tracker_pose());           // an unknown channel: typed by fingerprint
    const uint8_t odd[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    w.write("OPAQUE", t0 + 80, odd, sizeof odd);  // no s2c type
    auto ts = encode(sample_trial_state());
    w.write(channel::kTrialState, t0 + 90, ts.data(), ts.size() - 3);  // truncated
    w.write(channel::kRobotCmd, t0 + 100, sample_robot_state());       // another type on ROBOT_CMD
    w.write(channel::kRobotCmd, -5, sample_robot_cmd());               // before 1970
    w.close();
  }
  const McapExport r = export_log_as_mcap(log, out, {{"s2c.field", {{"field_length_m", "5.2"}}}}, "s2c test");
  EXPECT_EQ(r.events, 13);
  EXPECT_EQ(r.messages, 9);
  EXPECT_EQ(r.unknown_type, 1);
  EXPECT_EQ(r.undecodable, 2);
  EXPECT_EQ(r.bad_time, 1);
  EXPECT_EQ(r.skipped(), 4);
  EXPECT_NE(r.first_skipped.find("on OPAQUE"), std::string::npos) << r.first_skipped;
  EXPECT_EQ(r.per_channel.at(channel::kTrackerPose), 2);
  EXPECT_EQ(r.per_channel.at("OTHER_POSE"), 1);

  File f;
  ASSERT_NO_THROW(f = read_indexed(out));
  EXPECT_EQ(f.library, "s2c test");
  EXPECT_EQ(f.message_count, 9u);
  EXPECT_EQ(f.first, uint64_t(t0) * 1000);
  EXPECT_EQ(f.last, uint64_t(t0 + 70) * 1000);
  // One schema per type: seven types (TRACKER_POSE and OTHER_POSE share one).
  ASSERT_EQ(f.schemas.size(), 7u);
  for (auto& [id, s] : f.schemas) {
    EXPECT_EQ(s.encoding, "jsonschema");
    EXPECT_EQ(nlohmann::ordered_json::parse(s.data), json_schema(s.name)) << s.name;
  }
  ASSERT_EQ(f.channels.size(), 8u);
  std::map<std::string, uint16_t> by_topic;
  for (auto& [id, c] : f.channels) {
    by_topic[c.topic] = id;
    EXPECT_EQ(c.encoding, "json");
    EXPECT_EQ(f.schemas.at(c.schema).name, c.metadata.at("lcm_type"));
  }
  EXPECT_EQ(f.schemas.at(f.channels.at(by_topic.at("OTHER_POSE")).schema).name, "tracker_pose_t");

  // Each message: the log's event (by event number), its time x 1000 and
  // to_json of its bytes; publish time from the message's utime field.
  LogReader in(log);
  std::map<int64_t, LogEvent> events;
  while (auto ev = in.next()) events[ev->eventnum] = *ev;
  ASSERT_EQ(f.by_index.size(), 9u);
  for (const auto& m : f.by_index) {
    ASSERT_TRUE(events.count(m.sequence)) << m.sequence;
    const LogEvent& ev = events[m.sequence];
    EXPECT_EQ(f.channels.at(m.channel).topic, ev.channel);
    EXPECT_EQ(m.log_time, uint64_t(ev.utime) * 1000);
    const Json j = to_json(ev.data.data(), ev.data.size());
    EXPECT_EQ(m.data, json_line(j));
    const int64_t own = j.contains("utime") ? j["utime"].get<int64_t>() : 0;
    EXPECT_EQ(m.publish_time, own > 0 ? uint64_t(own) * 1000 : m.log_time) << ev.channel;
  }
  EXPECT_EQ(f.metadata.at("s2c.field").at("field_length_m"), "5.2");
  const auto& ex = f.metadata.at("s2c.export");
  EXPECT_EQ(ex.at("source"), log);
  EXPECT_EQ(ex.at("events"), "13");
  EXPECT_EQ(ex.at("messages"), "9");
  EXPECT_EQ(ex.at("skipped_unknown_type"), "1");
  EXPECT_EQ(ex.at("skipped_undecodable"), "2");
  EXPECT_EQ(ex.at("skipped_bad_time"), "1");
  EXPECT_EQ(ex.at("first_skipped"), r.first_skipped);
  EXPECT_EQ(read_stream(out).size(), 9u);
}

TEST(Mcap, AMissingLogIsBadInputAndWritesNothing) {
  const auto d = temp_dir();
  const std::string out = (d / "x.mcap").string();
  try {
    export_log_as_mcap((d / "nope.lcmlog").string(), out, {}, "s2c test");
    FAIL() << "exported a missing log";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.lcmlog"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_empty(d));
}
