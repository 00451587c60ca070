// LCM event-log files (the format lcm-logplayer replays and lcm-spy reads):
// write one round's traffic, read it back as (channel, utime, bytes).
//
//   comm::LogWriter log("runs/round_0007.lcmlog");   // writes round_0007.lcmlog.partial
//   auto id = log.record_from(bus);                 // everything the bus hears
//   ... round ...
//   bus.unsubscribe(id); log.close();               // fsync + rename to the final name
//
//   comm::LogReader in("runs/round_0007.lcmlog");
//   while (auto ev = in.next()) { if (ev->channel == comm::channel::kTrialState) ... }
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "backend/comm/bus.h"
#include "backend/comm/messages.h"

namespace lcm {
class LogFile;
}

namespace s2c::comm {

// Writes PATH.partial while open; close() (or the destructor) flushes, fsyncs
// and renames it to PATH, so a log at its final name is always complete and a
// crash leaves only a .partial file. Thread-safe (the receive thread writes).
//
// A recording (record_from) never throws into the bus: when a write fails
// (disk full) or the next event would pass `max_bytes`, recording stops, the
// file is closed and renamed as far as it got, and failure() says why; the
// owner reports it and carries on.
class LogWriter {
 public:
  // Creates parent folders. Throws std::runtime_error naming the path when it
  // cannot be created. max_bytes > 0 caps the file's size.
  explicit LogWriter(const std::string& path, int64_t max_bytes = 0);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  void write(const std::string& channel, int64_t utime, const void* data, size_t size);
  template <class T>
  void write(const std::string& channel, int64_t utime, const T& msg) {
    auto buf = encode(msg);
    write(channel, utime, buf.data(), buf.size());
  }
  // Subscribes raw to `channels` (an LCM pattern) on `bus` and writes every
  // message with its receive time. Unsubscribe before closing the log.
  Bus::SubscriptionId record_from(Bus& bus, const std::string& channels = ".*");

  void close();
  bool is_open() const;
  int64_t events() const;
  int64_t bytes() const;
  // Why recording stopped early ("" while it goes on or after a clean close).
  std::string failure() const;
  const std::string& path() const { return path_; }
  std::string partial_path() const { return path_ + ".partial"; }

 private:
  std::string path_;
  mutable std::mutex mu_;
  void close_locked();
  void write_locked(const std::string& channel, int64_t utime, const void* data, size_t size);

  std::unique_ptr<lcm::LogFile> file_;
  int64_t max_bytes_ = 0;
  int64_t events_ = 0, bytes_ = 0;
  std::string failure_;
};

struct LogEvent {
  int64_t eventnum = 0;
  int64_t utime = 0;  // microseconds since the epoch (receive time when recorded from a bus)
  std::string channel;
  std::vector<uint8_t> data;

  template <class T>
  DecodeStatus decode_as(T& out) const {
    return comm::decode(data.data(), data.size(), out);
  }
};

class LogReader {
 public:
  // InputError naming the file when it is missing or does not start like an
  // LCM log. An empty file is an empty log.
  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  // The next event, or nullopt at the end (a truncated last event ends the log).
  std::optional<LogEvent> next();
  // Every remaining event.
  std::vector<LogEvent> read_all();

 private:
  std::string path_;
  std::unique_ptr<lcm::LogFile> file_;
};

}  // namespace s2c::comm
