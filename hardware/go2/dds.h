// A small C++ face on Cyclone DDS's C API for the Go2 topics: a participant
// on a domain restricted to ONE named network interface (Cyclone's XML
// config passed to dds_create_domain), typed writers, and typed readers that
// take every waiting sample.
//
//   go2::DdsParticipant p({.iface = "eth0", .domain = 0});
//   go2::DdsReader<go2::LowState> states(p, go2::lowstate_descriptor(), go2::kLowStateTopic);
//   go2::DdsWriter<go2::LowCmd> cmds(p, go2::lowcmd_descriptor(), go2::kLowCmdTopic);
//   states.take([](const go2::LowState& s, const dds_sample_info_t&) { ... });
//   cmds.write(frame);
//
// Several participants in one process share the domain (it is created once,
// with the first participant's interface, and deleted with the last); asking
// for the same domain on another interface is an error. Default QoS, as the
// Unitree SDKs use, except reader history depth (so no frame is overwritten
// unseen between two takes).
//
// Development machines: DDS discovers peers by multicast, so anything that
// creates a participant runs only inside tests/tools/lcm-netns with iface "lo".
#pragma once

#include <dds/dds.h>

#include <stdexcept>
#include <string>

namespace s2c::go2 {

struct DdsOptions {
  std::string iface = "lo";  // the only interface Cyclone may use
  int domain = 0;            // the Go2 uses domain 0
};

// Cyclone's XML config restricting a domain to `iface`. Throws InputError
// when the name is not a plausible interface name (empty, too long, odd characters).
std::string cyclone_config_xml(const std::string& iface);
// Throws InputError when this machine has no interface of that name.
void check_interface(const std::string& iface);

// Throws std::runtime_error naming `what` when rc is a DDS error; returns rc.
dds_return_t dds_check(dds_return_t rc, const std::string& what);

class DdsParticipant {
 public:
  // Throws InputError for a bad interface or domain id, std::runtime_error
  // when Cyclone refuses.
  explicit DdsParticipant(const DdsOptions& o);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;
  dds_entity_t handle() const { return participant_; }
  const DdsOptions& options() const { return opt_; }

 private:
  DdsOptions opt_;
  dds_entity_t participant_ = 0;
};

template <class T>
class DdsWriter {
 public:
  DdsWriter(DdsParticipant& p, const dds_topic_descriptor_t& desc, const char* topic) {
    topic_ = dds_check(dds_create_topic(p.handle(), &desc, topic, nullptr, nullptr),
                       std::string("dds_create_topic ") + topic);
    writer_ = dds_check(dds_create_writer(p.handle(), topic_, nullptr, nullptr),
                        std::string("dds_create_writer ") + topic);
  }
  ~DdsWriter() {
    dds_delete(writer_);
    dds_delete(topic_);
  }
  DdsWriter(const DdsWriter&) = delete;
  DdsWriter& operator=(const DdsWriter&) = delete;
  // False when Cyclone could not write (counted in failures()).
  bool write(const T& sample) {
    if (dds_write(writer_, &sample) >= 0) return true;
    ++failures_;
    return false;
  }
  int64_t failures() const { return failures_; }
  // Readers currently matched (discovery done).
  int matched() const {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_, &st) < 0) return 0;
    return int(st.current_count);
  }

 private:
  dds_entity_t topic_ = 0, writer_ = 0;
  int64_t failures_ = 0;
};

template <class T>
class DdsReader {
 public:
  DdsReader(DdsParticipant& p, const dds_topic_descriptor_t& desc, const char* topic,
            int depth = 64) {
    topic_ = dds_check(dds_create_topic(p.handle(), &desc, topic, nullptr, nullptr),
                       std::string("dds_create_topic ") + topic);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
    reader_ = dds_create_reader(p.handle(), topic_, qos, nullptr);
    dds_delete_qos(qos);
    dds_check(reader_, std::string("dds_create_reader ") + topic);
  }
  ~DdsReader() {
    dds_delete(reader_);
    dds_delete(topic_);
  }
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;

  // Takes every waiting sample, oldest first, and calls f(const T&, const
  // dds_sample_info_t&) for each one with valid data. Returns how many.
  template <class F>
  int take(F&& f) {
    int n = 0;
    for (;;) {
      T sample{};
      void* buf = &sample;
      dds_sample_info_t info{};
      dds_return_t rc = dds_take(reader_, &buf, &info, 1, 1);
      if (rc <= 0) break;
      if (!info.valid_data) continue;
      f(static_cast<const T&>(sample), static_cast<const dds_sample_info_t&>(info));
      ++n;
    }
    return n;
  }
  // Writers currently matched.
  int matched() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
    return int(st.current_count);
  }

 private:
  dds_entity_t topic_ = 0, reader_ = 0;
};

}  // namespace s2c::go2
