#include "hardware/go2/sport_dds.h"

namespace s2c::go2 {

SportClientPort::SportClientPort(const DdsOptions& o, bool requests) : participant_(o) {
  if (requests)
    requests_ = std::make_unique<DdsWriter<SportRequest>>(participant_, sport_request_descriptor(),
                                                          kSportRequestTopic);
  replies_ = std::make_unique<DdsOwningReader<SportResponse>>(
      participant_, sport_response_descriptor(), kSportResponseTopic);
  states_ = std::make_unique<DdsReader<SportModeState>>(participant_, sport_state_descriptor(),
                                                        kSportStateTopic, 8);
}

SportClientPort::~SportClientPort() {
  requests_.reset();
  replies_.reset();
  states_.reset();
}

bool SportClientPort::send(const SportCall& c) {
  if (!requests_) return false;
  SportRequest r;
  fill_request(c, r);
  return requests_->write(r);
}

std::vector<SportReply> SportClientPort::take_replies() {
  std::vector<SportReply> out;
  replies_->take([&](const SportResponse& r, const dds_sample_info_t&) {
    out.push_back({r.header.identity.id, r.header.identity.api_id, r.header.status.code});
  });
  return out;
}

SportRobotPort::SportRobotPort(const DdsOptions& o) : participant_(o) {
  requests_ = std::make_unique<DdsOwningReader<SportRequest>>(
      participant_, sport_request_descriptor(), kSportRequestTopic, 256);
  replies_ = std::make_unique<DdsWriter<SportResponse>>(participant_, sport_response_descriptor(),
                                                        kSportResponseTopic);
  states_ = std::make_unique<DdsWriter<SportModeState>>(participant_, sport_state_descriptor(),
                                                        kSportStateTopic);
}

SportRobotPort::~SportRobotPort() {
  requests_.reset();
  replies_.reset();
  states_.reset();
}

std::vector<SportCall> SportRobotPort::poll() {
  std::vector<SportCall> out;
  requests_->take([&](const SportRequest& r, const dds_sample_info_t&) {
    received_.fetch_add(1);
    out.push_back(read_request(r));
  });
  return out;
}

void SportRobotPort::respond(const SportCall& c, int32_t code) {
  SportResponse r{};
  r.header.identity.id = c.id;
  r.header.identity.api_id = c.api_id;
  r.header.status.code = code;
  char empty[1] = {0};
  r.data = empty;
  replies_->write(r);
}

void SportRobotPort::publish_state(const SportModeState& s) { states_->write(s); }

}  // namespace s2c::go2
