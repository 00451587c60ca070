// MCAP files, the log container Foxglove and other robotics tools open: a
// writer of the format's records, and an LCM round log exported as MCAP with
// every message as JSON.
//
//   comm::McapWriter w("round_7.mcap", {.library = "s2c 0.1.0"});  // writes round_7.mcap.tmp.PID
//   uint16_t s = w.add_schema("trial_state_t", "jsonschema", schema_json);
//   uint16_t c = w.add_channel(s, "TRIAL_STATE", "json");
//   w.add_message(c, log_time_ns, publish_time_ns, payload);
//   w.add_metadata("s2c.round", {{"round", "7"}});
//   w.finish();  // summary and footer, fsync, rename to round_7.mcap
//
//   auto r = comm::export_log_as_mcap("logs/session_1/round_7.lcmlog", "round_7.mcap", meta, "s2c 0.1.0");
//
// The layout follows the format specification "MCAP" (Foxglove), major
// version 0: magic; Header; the data section (Schema, Channel and Message
// records in uncompressed Chunks, each chunk followed by one Message Index per
// channel it holds; Metadata records between chunks; Data End with the CRC-32
// of every byte before it); the summary section (Schema, Channel, Statistics,
// Chunk Index and Metadata Index records, grouped by opcode); one Summary
// Offset per group; Footer (with the CRC-32 of the summary, the offsets and
// the footer's first fields); magic. Integers are little-endian; a string is
// a u32 byte length and UTF-8; a map is a u32 byte length and its pairs.
//
// Library s2c_mcap (backend/comm/CMakeLists.txt), not s2c_comm: it needs
// zlib, which the installed package does not name, so libs2c_mcap stays
// inside s2c (this header is installed with the rest of backend/comm's).
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace s2c::comm {

// Record opcodes (the specification's names).
namespace mcap_op {
inline constexpr uint8_t kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
                         kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kMetadata = 0x0C,
                         kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F;
}  // namespace mcap_op

// The 8 bytes that start and end every MCAP file: 0x89 "MCAP0\r\n".
inline constexpr std::string_view kMcapMagic{"\x89MCAP0\r\n", 8};

// CRC-32 (ISO-HDLC, the zip and PNG one) as MCAP uses it; `crc` continues an
// earlier value. crc32("123456789") == 0xCBF43926.
uint32_t mcap_crc32(std::string_view data, uint32_t crc = 0);

using McapMap = std::map<std::string, std::string>;

struct McapOptions {
  std::string profile;              // Header profile ("" : none of the well-known ones)
  std::string library;              // Header library, e.g. "s2c 0.1.0"
  uint64_t chunk_bytes = 1u << 20;  // a chunk is closed once its records pass this size
};

// Writes an indexed MCAP file. Until finish() the bytes go to
// PATH.tmp.PID; finish() completes the file, fsyncs and renames it to PATH,
// so a file at its final name is always whole. Destroyed unfinished, the
// temporary file is removed. Not thread-safe.
class McapWriter {
 public:
  // Creates parent folders; std::runtime_error naming the path when the file
  // cannot be created.
  explicit McapWriter(const std::string& path, McapOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids count from 1 (schema id 0 means "no schema"); std::length_error past 65535.
  uint16_t add_schema(const std::string& name, const std::string& encoding, std::string_view data);
  // Channel ids count from 0. std::invalid_argument for a schema id not added.
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const McapMap& metadata = {});
  // Times in nanoseconds. std::invalid_argument for a channel id not added.
  void add_message(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, std::string_view data,
                   uint32_t sequence = 0);
  void add_metadata(const std::string& name, const McapMap& metadata);

  // Writes the last chunk, the summary and the footer, then renames the file
  // into place. std::runtime_error when a write fails (the file is removed).
  void finish();

  const std::string& path() const { return path_; }
  std::string temp_path() const { return tmp_; }
  uint64_t messages() const { return message_count_; }
  uint64_t bytes() const { return pos_; }

 private:
  void write(std::string_view bytes);
  void close_chunk();
  void fail(const std::string& what);

  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, records_size;
  };
  struct MetadataIndex {
    uint64_t offset, length;
    std::string name;
  };

  std::string path_, tmp_;
  McapOptions opt_;
  std::FILE* file_ = nullptr;
  bool finished_ = false;
  uint64_t pos_ = 0;
  uint32_t data_crc_ = 0;
  std::vector<std::string> schemas_, channels_;  // their records, for the summary
  std::string chunk_;                            // the open chunk's records
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_message_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (log time, offset)
  std::vector<ChunkIndex> chunks_;
  std::vector<MetadataIndex> metadata_;
  uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::map<uint16_t, uint64_t> channel_counts_;
};

struct McapMetadata {
  std::string name;
  McapMap entries;
};

// What export_log_as_mcap did with a log's events.
struct McapExport {
  int64_t events = 0;                          // events in the LCM log
  int64_t messages = 0;                        // written as MCAP messages
  int64_t unknown_type = 0;                    // skipped: neither the channel nor the fingerprint names an s2c type
  int64_t undecodable = 0;                     // skipped: not a valid message of its type
  int64_t bad_time = 0;                        // skipped: a receive time before 1970 or past 2262 (no u64 ns)
  std::map<std::string, int64_t> per_channel;  // messages per LCM channel
  std::string first_skipped;                   // "event N on CHANNEL: why" of the first skipped event
  int64_t skipped() const { return unknown_type + undecodable + bad_time; }
};

// The LCM log at `log_path` (LogReader: an InputError naming it when missing
// or not a log) as an MCAP file at `out_path` (McapWriter: atomic): one
// Schema per s2c type the log holds (encoding "jsonschema", data
// json_schema(type)), one Channel per LCM channel and type (topic = the LCM
// channel, message encoding "json", metadata lcm_type), one Message per
// decodable event (log time = the event's utime x 1000 ns, publish time =
// the message's own utime field x 1000 when it has a positive one, sequence =
// the LCM event number, data = json_line(to_json(bytes))), then `metadata`
// and an "s2c.export" record with the counts below. The type of an event is
// the one its channel carries (channel_type), else the one its fingerprint
// names (type_of); events of no s2c type or that fail to decode are counted,
// not written.
McapExport export_log_as_mcap(const std::string& log_path, const std::string& out_path,
                              const std::vector<McapMetadata>& metadata, const std::string& library);

}  // namespace s2c::comm
