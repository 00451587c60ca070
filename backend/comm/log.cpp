#include "backend/comm/log.h"

#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "backend/base/error.h"
#include "backend/base/fileio.h"

namespace s2c::comm {

namespace {
// Every LCM log event starts with this sync word (big-endian).
constexpr uint8_t kLogMagic[4] = {0xED, 0xA1, 0xDA, 0x01};
}  // namespace

LogWriter::LogWriter(const std::string& path, int64_t max_bytes) : path_(path), max_bytes_(max_bytes) {
  std::filesystem::path p(path);
  if (p.has_parent_path()) make_dirs(p.parent_path().string());
  file_ = std::make_unique<lcm::LogFile>(partial_path(), "w");
  if (!file_->good()) {
    file_.reset();
    throw std::runtime_error(partial_path() + ": cannot create LCM log (" + std::strerror(errno) + ")");
  }
}

LogWriter::~LogWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "s2c: %s\n", e.what());
  }
}

namespace {
// Bytes one event takes in the file: sync word, event number, timestamp,
// channel length, data length, channel, data.
int64_t event_bytes(const std::string& channel, size_t size) {
  return 4 + 8 + 8 + 4 + 4 + int64_t(channel.size()) + int64_t(size);
}
}  // namespace

void LogWriter::write(const std::string& channel, int64_t utime, const void* data, size_t size) {
  std::lock_guard<std::mutex> lock(mu_);
  write_locked(channel, utime, data, size);
}

void LogWriter::write_locked(const std::string& channel, int64_t utime, const void* data, size_t size) {
  if (!file_) throw std::logic_error(path_ + ": LCM log already closed");
  if (size > static_cast<size_t>(LCM_MAX_MESSAGE_SIZE))
    throw std::length_error(path_ + ": message on " + channel + " too large for an LCM log");
  const int64_t n = event_bytes(channel, size);
  if (max_bytes_ > 0 && bytes_ + n > max_bytes_)
    throw std::length_error(path_ + ": size cap of " + std::to_string(max_bytes_) + " bytes reached");
  lcm::LogEvent ev{};
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(size);
  ev.data = const_cast<void*>(data);  // LogFile only reads it
  if (file_->writeEvent(&ev) != 0)
    throw std::runtime_error(partial_path() + ": write failed (" + std::strerror(errno) + ")");
  ++events_;
  bytes_ += n;
}

Bus::SubscriptionId LogWriter::record_from(Bus& bus, const std::string& channels) {
  return bus.subscribe_raw(channels, [this](const RawMessage& m) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!file_) return;  // stopped (failure_ says why) or closed
    try {
      write_locked(m.channel, m.recv_utime, m.data, m.size);
    } catch (const std::exception& e) {
      failure_ = e.what();
      try {
        close_locked();  // keep what was written, at its final name
      } catch (const std::exception& c) {
        failure_ += std::string("; ") + c.what();
      }
    }
  });
}

void LogWriter::close() {
  std::lock_guard<std::mutex> lock(mu_);
  close_locked();
}

std::string LogWriter::failure() const {
  std::lock_guard<std::mutex> lock(mu_);
  return failure_;
}

int64_t LogWriter::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

void LogWriter::close_locked() {
  if (!file_) return;
  std::FILE* f = file_->getFilePtr();
  bool ok = f != nullptr && std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  int err = errno;
  file_.reset();  // fclose
  if (!ok) throw std::runtime_error(partial_path() + ": flush failed (" + std::strerror(err) + ")");
  if (std::rename(partial_path().c_str(), path_.c_str()) != 0)
    throw std::runtime_error(path_ + ": rename failed (" + std::strerror(errno) + ")");
}

bool LogWriter::is_open() const {
  std::lock_guard<std::mutex> lock(mu_);
  return file_ != nullptr;
}

int64_t LogWriter::events() const {
  std::lock_guard<std::mutex> lock(mu_);
  return events_;
}

LogReader::LogReader(const std::string& path) : path_(path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw_input(path, "LCM log", path, std::string("cannot open it (") + std::strerror(errno) + ")");
  uint8_t head[4] = {0, 0, 0, 0};
  size_t n = std::fread(head, 1, 4, f);
  std::fclose(f);
  if (n != 0 && (n < 4 || std::memcmp(head, kLogMagic, 4) != 0))
    throw_input(path, "LCM log", path, "not an LCM event log (no sync word at the start)");
  file_ = std::make_unique<lcm::LogFile>(path, "r");
  if (!file_->good()) throw_input(path, "LCM log", path, "LCM cannot open it");
}

LogReader::~LogReader() = default;

std::optional<LogEvent> LogReader::next() {
  if (!file_) return std::nullopt;
  const lcm::LogEvent* ev = file_->readNextEvent();
  if (ev == nullptr) return std::nullopt;
  LogEvent out;
  out.eventnum = ev->eventnum;
  out.utime = ev->timestamp;
  out.channel = ev->channel;
  if (ev->datalen > 0) {
    const auto* b = static_cast<const uint8_t*>(ev->data);
    out.data.assign(b, b + ev->datalen);
  }
  return out;
}

std::vector<LogEvent> LogReader::read_all() {
  std::vector<LogEvent> all;
  while (auto ev = next()) all.push_back(std::move(*ev));
  return all;
}

}  // namespace s2c::comm
