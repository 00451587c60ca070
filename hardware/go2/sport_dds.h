// The two ends of sport mode over DDS (types in sport_types.h):
//
//   SportClientPort  the driver's end (`s2c go2-bridge --mode sport`): writes
//                    rt/api/sport/request, reads rt/api/sport/response and
//                    rt/sportmodestate.
//   SportRobotPort   the robot's end, for a simulated robot (`s2c twin --dds
//                    --sport`, tests): reads the requests, answers them and
//                    publishes rt/sportmodestate.
//
// Request_/Response_ carry strings and sequences: the readers here release
// what Cyclone allocated for each sample after the callback returns.
// Development machines: only inside tests/tools/lcm-netns with iface "lo".
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hardware/go2/dds.h"
#include "hardware/go2/sport_types.h"

namespace s2c::go2 {

// A reader for types with strings or sequences: each sample's contents are
// freed (dds_sample_free) after f(sample, info) returns.
template <class T>
class DdsOwningReader {
 public:
  DdsOwningReader(DdsParticipant& p, const dds_topic_descriptor_t& desc, const char* topic,
                  int depth = 64)
      : desc_(desc) {
    topic_ = dds_check(dds_create_topic(p.handle(), &desc, topic, nullptr, nullptr),
                       std::string("dds_create_topic ") + topic);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
    reader_ = dds_create_reader(p.handle(), topic_, qos, nullptr);
    dds_delete_qos(qos);
    dds_check(reader_, std::string("dds_create_reader ") + topic);
  }
  ~DdsOwningReader() {
    dds_delete(reader_);
    dds_delete(topic_);
  }
  DdsOwningReader(const DdsOwningReader&) = delete;
  DdsOwningReader& operator=(const DdsOwningReader&) = delete;

  template <class F>
  int take(F&& f) {
    int n = 0;
    for (;;) {
      T sample{};
      void* buf = &sample;
      dds_sample_info_t info{};
      const dds_return_t rc = dds_take(reader_, &buf, &info, 1, 1);
      if (rc <= 0) break;
      if (info.valid_data) {
        f(static_cast<const T&>(sample), static_cast<const dds_sample_info_t&>(info));
        ++n;
      }
      dds_sample_free(&sample, &desc_, DDS_FREE_CONTENTS);
    }
    return n;
  }
  int matched() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
    return int(st.current_count);
  }

 private:
  const dds_topic_descriptor_t& desc_;
  dds_entity_t topic_ = 0, reader_ = 0;
};

struct SportReply {
  int64_t id = 0, api_id = 0;
  int32_t code = 0;
};

class SportClientPort {
 public:
  // `requests` false: no request writer at all (a dry run).
  explicit SportClientPort(const DdsOptions& o, bool requests = true);
  ~SportClientPort();
  // False when Cyclone could not write (or there is no writer).
  bool send(const SportCall& c);
  // Every response since the last call.
  std::vector<SportReply> take_replies();
  // Takes every waiting rt/sportmodestate sample, oldest first: f(const SportModeState&).
  template <class F>
  int take_states(F&& f) {
    return states_->take([&](const SportModeState& s, const dds_sample_info_t&) { f(s); });
  }
  int listeners() const { return requests_ ? requests_->matched() : 0; }  // request readers matched
  int robots() const { return states_->matched(); }       // sportmodestate writers matched

 private:
  DdsParticipant participant_;
  std::unique_ptr<DdsWriter<SportRequest>> requests_;
  std::unique_ptr<DdsOwningReader<SportResponse>> replies_;
  std::unique_ptr<DdsReader<SportModeState>> states_;
};

class SportRobotPort {
 public:
  explicit SportRobotPort(const DdsOptions& o);
  ~SportRobotPort();
  // Every request since the last call, oldest first.
  std::vector<SportCall> poll();
  void respond(const SportCall& c, int32_t code);
  void publish_state(const SportModeState& s);
  int callers() const { return requests_->matched(); }      // request writers matched
  int listeners() const { return states_->matched(); }      // sportmodestate readers matched
  int64_t requests_received() const { return received_.load(); }

 private:
  DdsParticipant participant_;
  std::unique_ptr<DdsOwningReader<SportRequest>> requests_;
  std::unique_ptr<DdsWriter<SportResponse>> replies_;
  std::unique_ptr<DdsWriter<SportModeState>> states_;
  std::atomic<int64_t> received_{0};
};

}  // namespace s2c::go2
