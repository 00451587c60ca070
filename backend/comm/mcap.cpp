#include "backend/comm/mcap.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "backend/base/fileio.h"
#include "backend/comm/json.h"
#include "backend/comm/log.h"
#include "backend/comm/messages.h"

namespace s2c::comm {

namespace {

template <class T>
void put(std::string& b, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) b.push_back(static_cast<char>(static_cast<uint64_t>(v) >> (8 * i)));
}

uint32_t len32(size_t n, const char* what) {
  if (n > std::numeric_limits<uint32_t>::max())
    throw std::length_error(std::string("MCAP: ") + what + " of " + std::to_string(n) + " bytes (at most 4 GiB)");
  return static_cast<uint32_t>(n);
}

void put_string(std::string& b, std::string_view s) {
  put(b, len32(s.size(), "string"));
  b.append(s);
}

void put_map(std::string& b, const McapMap& m) {
  std::string pairs;
  for (const auto& [k, v] : m) {
    put_string(pairs, k);
    put_string(pairs, v);
  }
  put(b, len32(pairs.size(), "map"));
  b += pairs;
}

// A map of u16 keys to u64 values (channel id -> count or offset).
void put_id_map(std::string& b, const std::map<uint16_t, uint64_t>& m) {
  put(b, len32(m.size() * 10, "map"));
  for (const auto& [k, v] : m) {
    put(b, k);
    put(b, v);
  }
}

std::string record(uint8_t opcode, std::string_view content) {
  std::string r;
  r.reserve(9 + content.size());
  put(r, opcode);
  put(r, static_cast<uint64_t>(content.size()));
  r.append(content);
  return r;
}

}  // namespace

uint32_t mcap_crc32(std::string_view data, uint32_t crc) {
  // zlib's crc32 takes a uInt length: feed large buffers in pieces.
  const auto* p = reinterpret_cast<const Bytef*>(data.data());
  size_t n = data.size();
  uLong c = crc;
  while (n > 0) {
    const uInt step = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    c = ::crc32(c, p, step);
    p += step;
    n -= step;
  }
  return static_cast<uint32_t>(c);
}

// ---- McapWriter -----------------------------------------------------------

McapWriter::McapWriter(const std::string& path, McapOptions options)
    : path_(path), tmp_(path + ".tmp." + std::to_string(::getpid())), opt_(std::move(options)) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) make_dirs(parent.string());
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot create " + tmp_ + ": " + std::strerror(errno));
  write(kMcapMagic);
  std::string h;
  put_string(h, opt_.profile);
  put_string(h, opt_.library);
  write(record(mcap_op::kHeader, h));
}

McapWriter::~McapWriter() {
  if (file_) std::fclose(file_);
  if (!finished_) std::remove(tmp_.c_str());
}

void McapWriter::fail(const std::string& what) {
  const std::string why = what + (errno ? std::string(": ") + std::strerror(errno) : std::string());
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::remove(tmp_.c_str());
  throw std::runtime_error(path_ + ": " + why);
}

void McapWriter::write(std::string_view bytes) {
  if (!file_) throw std::logic_error("McapWriter: write after finish or failure");
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("write failed");
  pos_ += bytes.size();
  data_crc_ = mcap_crc32(bytes, data_crc_);
}

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, std::string_view data) {
  if (schemas_.size() >= 65535) throw std::length_error("McapWriter: more than 65535 schemas");
  const auto id = static_cast<uint16_t>(schemas_.size() + 1);
  std::string c;
  put(c, id);
  put_string(c, name);
  put_string(c, encoding);
  put_string(c, data);  // u32 length and the bytes, as a string
  schemas_.push_back(record(mcap_op::kSchema, c));
  chunk_ += schemas_.back();
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const McapMap& metadata) {
  if (schema_id > schemas_.size())
    throw std::invalid_argument("McapWriter: schema id " + std::to_string(schema_id) + " was not added");
  if (channels_.size() > 65535) throw std::length_error("McapWriter: more than 65536 channels");
  const auto id = static_cast<uint16_t>(channels_.size());
  std::string c;
  put(c, id);
  put(c, schema_id);
  put_string(c, topic);
  put_string(c, message_encoding);
  put_map(c, metadata);
  channels_.push_back(record(mcap_op::kChannel, c));
  chunk_ += channels_.back();
  return id;
}

void McapWriter::add_message(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, std::string_view data,
                             uint32_t sequence) {
  if (channel_id >= channels_.size())
    throw std::invalid_argument("McapWriter: channel id " + std::to_string(channel_id) + " was not added");
  const uint64_t offset = chunk_.size();
  put(chunk_, mcap_op::kMessage);
  put(chunk_, static_cast<uint64_t>(2 + 4 + 8 + 8 + data.size()));
  put(chunk_, channel_id);
  put(chunk_, sequence);
  put(chunk_, log_time);
  put(chunk_, publish_time);
  chunk_.append(data);
  chunk_index_[channel_id].emplace_back(log_time, offset);
  if (!chunk_has_message_) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_has_message_ = true;
  if (message_count_ == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= opt_.chunk_bytes) close_chunk();
}

void McapWriter::add_metadata(const std::string& name, const McapMap& metadata) {
  std::string c;
  put_string(c, name);
  put_map(c, metadata);
  const uint64_t offset = pos_;
  write(record(mcap_op::kMetadata, c));
  metadata_.push_back({offset, pos_ - offset, name});
}

void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci{};
  ci.start_time = chunk_has_message_ ? chunk_start_ : 0;
  ci.end_time = chunk_has_message_ ? chunk_end_ : 0;
  ci.records_size = chunk_.size();
  std::string c;
  put(c, ci.start_time);
  put(c, ci.end_time);
  put(c, ci.records_size);
  put(c, mcap_crc32(chunk_));
  put_string(c, "");  // no compression
  put(c, static_cast<uint64_t>(chunk_.size()));
  c += chunk_;
  ci.offset = pos_;
  write(record(mcap_op::kChunk, c));
  ci.length = pos_ - ci.offset;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string m;
    put(m, channel);
    put(m, len32(entries.size() * 16, "message index"));
    for (const auto& [t, off] : entries) {
      put(m, t);
      put(m, off);
    }
    ci.index_offsets[channel] = pos_;
    write(record(mcap_op::kMessageIndex, m));
  }
  ci.index_length = pos_ - (ci.offset + ci.length);
  chunks_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_message_ = false;
}

void McapWriter::finish() {
  if (finished_) return;
  close_chunk();
  std::string de;
  put(de, data_crc_);
  write(record(mcap_op::kDataEnd, de));

  const uint64_t summary_start = pos_;
  std::string summary;
  struct Group {
    uint8_t opcode;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](uint8_t opcode, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const uint64_t start = summary_start + summary.size();
    for (const auto& r : records) summary += r;
    groups.push_back({opcode, start, summary_start + summary.size() - start});
  };
  group(mcap_op::kSchema, schemas_);
  group(mcap_op::kChannel, channels_);
  {
    std::string s;
    put(s, message_count_);
    put(s, static_cast<uint16_t>(schemas_.size()));
    put(s, static_cast<uint32_t>(channels_.size()));
    put(s, uint32_t{0});  // attachments
    put(s, static_cast<uint32_t>(metadata_.size()));
    put(s, static_cast<uint32_t>(chunks_.size()));
    put(s, first_time_);
    put(s, last_time_);
    put_id_map(s, channel_counts_);
    group(mcap_op::kStatistics, {record(mcap_op::kStatistics, s)});
  }
  std::vector<std::string> recs;
  for (const auto& ci : chunks_) {
    std::string s;
    put(s, ci.start_time);
    put(s, ci.end_time);
    put(s, ci.offset);
    put(s, ci.length);
    put_id_map(s, ci.index_offsets);
    put(s, ci.index_length);
    put_string(s, "");
    put(s, ci.records_size);  // compressed size: uncompressed
    put(s, ci.records_size);
    recs.push_back(record(mcap_op::kChunkIndex, s));
  }
  group(mcap_op::kChunkIndex, recs);
  recs.clear();
  for (const auto& mi : metadata_) {
    std::string s;
    put(s, mi.offset);
    put(s, mi.length);
    put_string(s, mi.name);
    recs.push_back(record(mcap_op::kMetadataIndex, s));
  }
  group(mcap_op::kMetadataIndex, recs);

  const uint64_t offsets_start = summary_start + summary.size();
  for (const auto& g : groups) {
    std::string s;
    put(s, g.opcode);
    put(s, g.start);
    put(s, g.length);
    summary += record(mcap_op::kSummaryOffset, s);
  }
  std::string footer;
  put(footer, mcap_op::kFooter);
  put(footer, uint64_t{8 + 8 + 4});
  put(footer, summary_start);
  put(footer, offsets_start);
  put(footer, mcap_crc32(footer, mcap_crc32(summary)));
  write(summary);
  write(footer);
  write(kMcapMagic);

  errno = 0;
  if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) fail("flush failed");
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) fail("close failed");
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("rename of " + tmp_ + " failed");
  finished_ = true;
}

// ---- an LCM log as MCAP ---------------------------------------------------

McapExport export_log_as_mcap(const std::string& log_path, const std::string& out_path,
                              const std::vector<McapMetadata>& metadata, const std::string& library) {
  LogReader in(log_path);
  McapWriter w(out_path, {.profile = "", .library = library});
  McapExport r;
  std::map<std::string, uint16_t> schema_of;                           // type -> schema id
  std::map<std::pair<std::string, std::string>, uint16_t> channel_of;  // (channel, type) -> channel id
  auto skip = [&](int64_t& counter, const LogEvent& ev, const std::string& why) {
    ++counter;
    if (r.first_skipped.empty())
      r.first_skipped = "event " + std::to_string(ev.eventnum) + " on " + ev.channel + ": " + why;
  };
  constexpr int64_t kMaxUs = std::numeric_limits<int64_t>::max() / 1000;
  while (auto ev = in.next()) {
    ++r.events;
    std::string type = channel_type(ev->channel);
    if (type.empty()) type = type_of(ev->data.data(), ev->data.size());
    if (type.empty()) {
      char fp[32];
      std::snprintf(fp, sizeof fp, "%016llx",
                    static_cast<unsigned long long>(fingerprint_of(ev->data.data(), ev->data.size())));
      skip(r.unknown_type, *ev, std::string("no s2c type has the fingerprint 0x") + fp);
      continue;
    }
    if (ev->utime < 0 || ev->utime > kMaxUs) {
      skip(r.bad_time, *ev, "utime " + std::to_string(ev->utime) + " has no u64 nanosecond time");
      continue;
    }
    Json j;
    try {
      j = to_json(ev->data.data(), ev->data.size(), type);
    } catch (const DecodeError& e) {
      skip(r.undecodable, *ev, e.what());
      continue;
    }
    auto s = schema_of.find(type);
    if (s == schema_of.end())
      s = schema_of.emplace(type, w.add_schema(type, "jsonschema", json_line(json_schema(type)))).first;
    auto c = channel_of.find({ev->channel, type});
    if (c == channel_of.end())
      c = channel_of
              .emplace(std::pair{ev->channel, type},
                       w.add_channel(s->second, ev->channel, "json", {{"lcm_type", type}}))
              .first;
    const uint64_t log_time = static_cast<uint64_t>(ev->utime) * 1000;
    uint64_t publish_time = log_time;
    if (auto u = j.find("utime"); u != j.end() && u->is_number_integer()) {
      const int64_t us = u->get<int64_t>();
      if (us > 0 && us <= kMaxUs) publish_time = static_cast<uint64_t>(us) * 1000;
    }
    w.add_message(c->second, log_time, publish_time, json_line(j), static_cast<uint32_t>(ev->eventnum));
    ++r.messages;
    ++r.per_channel[ev->channel];
  }
  for (const auto& m : metadata) w.add_metadata(m.name, m.entries);
  w.add_metadata("s2c.export", {{"source", log_path},
                                {"events", std::to_string(r.events)},
                                {"messages", std::to_string(r.messages)},
                                {"skipped_unknown_type", std::to_string(r.unknown_type)},
                                {"skipped_undecodable", std::to_string(r.undecodable)},
                                {"skipped_bad_time", std::to_string(r.bad_time)},
                                {"first_skipped", r.first_skipped}});
  w.finish();
  return r;
}

}  // namespace s2c::comm
