// backend/foxglove: the protocol's pure parts (frames, requests,
// subscriptions), the scene and filter channels built from TRIAL_STATE, and
// the server on loopback with a hand-made WebSocket client: a bad request is
// answered with a status, a client that stops reading is dropped while the
// bus goes on, bad options name their flag.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/foxglove/protocol.h"
#include "backend/foxglove/scene.h"
#include "backend/foxglove/server.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::foxglove;
using comm::testing::sample_trial_state;

namespace {

uint64_t le(const std::string& s, size_t at, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | uint8_t(s[at + size_t(i)]);
  return v;
}

// The keys of every object in `v` are those its schema lists (recursively,
// through arrays); "" or the path of the first mismatch.
std::string shape_mismatch(const Json& schema, const Json& v, const std::string& path) {
  if (!schema.contains("type")) return "";
  const Json& t = schema["type"];
  if (t == "object" && schema.contains("properties")) {
    if (!v.is_object()) return path;
    std::set<std::string> want, have;
    for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) want.insert(it.key());
    for (auto it = v.begin(); it != v.end(); ++it) have.insert(it.key());
    if (want != have) return path + " (fields)";
    for (auto it = v.begin(); it != v.end(); ++it) {
      std::string bad = shape_mismatch(schema["properties"][it.key()], it.value(), path + "." + it.key());
      if (!bad.empty()) return bad;
    }
    return "";
  }
  if (t == "array") {
    if (!v.is_array()) return path;
    for (size_t i = 0; i < v.size(); ++i) {
      std::string bad = shape_mismatch(schema["items"], v[i], path + "[" + std::to_string(i) + "]");
      if (!bad.empty()) return bad;
    }
    return "";
  }
  if (t == "number") return v.is_number() ? "" : path;
  if (t == "integer") return v.is_number_integer() ? "" : path;
  if (t == "string") return v.is_string() ? "" : path;
  if (t == "boolean") return v.is_boolean() ? "" : path;
  return "";
}

const Json* entity(const Json& scene, const std::string& id) {
  for (const auto& e : scene["entities"])
    if (e["id"] == id) return &e;
  return nullptr;
}

}  // namespace

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionTimeLittleEndianThenPayload) {
  const std::string f = message_data(0x01020304u, 0x1122334455667788ull, "{\"a\":1}");
  ASSERT_EQ(f.size(), 13u + 7u);
  EXPECT_EQ(uint8_t(f[0]), 0x01);
  EXPECT_EQ(le(f, 1, 4), 0x01020304u);
  EXPECT_EQ(le(f, 5, 8), 0x1122334455667788ull);
  EXPECT_EQ(f.substr(13), "{\"a\":1}");
}

TEST(FoxgloveProtocol, ServerMessagesCarryTheSpecsFields) {
  Json info = server_info("s2c", "17");
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "s2c");
  EXPECT_TRUE(info["capabilities"].is_array() && info["capabilities"].empty());
  EXPECT_EQ(info["sessionId"], "17");
  Channel c{5, "TRIAL_STATE", "json", "trial_state_t", "{}"};
  Json a = advertise({c});
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 1u);
  EXPECT_EQ(a["channels"][0]["id"], 5);
  EXPECT_EQ(a["channels"][0]["topic"], "TRIAL_STATE");
  EXPECT_EQ(a["channels"][0]["encoding"], "json");
  EXPECT_EQ(a["channels"][0]["schemaName"], "trial_state_t");
  EXPECT_EQ(a["channels"][0]["schemaEncoding"], "jsonschema");
  EXPECT_EQ(unadvertise({5, 6})["channelIds"], Json::array({5, 6}));
  Json s = status(Level::warning, "no");
  EXPECT_EQ(s["op"], "status");
  EXPECT_EQ(s["level"], 1);
  EXPECT_EQ(s["message"], "no");
}

TEST(FoxgloveProtocol, RequestsParseOrSayWhatIsWrong) {
  auto sub = parse_request(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":4}]})");
  ASSERT_TRUE(sub.request) << sub.error;
  EXPECT_EQ(sub.request->kind, ClientRequest::subscribe);
  ASSERT_EQ(sub.request->subscriptions.size(), 2u);
  EXPECT_EQ(sub.request->subscriptions[1].id, 7u);
  EXPECT_EQ(sub.request->subscriptions[1].channel_id, 4u);
  auto unsub = parse_request(R"({"op":"unsubscribe","subscriptionIds":[7,0]})");
  ASSERT_TRUE(unsub.request) << unsub.error;
  EXPECT_EQ(unsub.request->subscription_ids, (std::vector<uint32_t>{7, 0}));
  struct Case {
    const char* text;
    const char* says;
  };
  for (const Case& c : std::vector<Case>{
           {"not json", "not a JSON object"},
           {"[1,2]", "not a JSON object"},
           {R"({"subscriptions":[]})", "no \"op\""},
           {R"({"op":"advertise","channels":[]})", "\"advertise\" is not offered"},
           {R"({"op":"subscribe"})", "\"subscriptions\" is not an array"},
           {R"({"op":"subscribe","subscriptions":[{"id":1}]})", "no \"channelId\""},
           {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":3}]})", "\"id\" = -1"},
           {R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":3}]})", "\"id\" = 4294967296"},
           {R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":3}]})", "\"id\" = 1.5"},
           {R"({"op":"unsubscribe","subscriptionIds":["a"]})", "\"id\" = \"a\""},
       }) {
    auto r = parse_request(c.text);
    EXPECT_FALSE(r.request) << c.text;
    EXPECT_NE(r.error.find(c.says), std::string::npos) << c.text << " -> " << r.error;
  }
}

TEST(FoxgloveProtocol, SubscriptionsRefuseUnknownChannelsAndReusedIds) {
  std::map<uint32_t, Channel> adv{{3, Channel{3, "A", "json", "a", "{}"}}, {4, Channel{4, "B", "json", "b", "{}"}}};
  Subscriptions s;
  ClientRequest r;
  r.subscriptions = {{0, 3}, {1, 4}, {2, 9}, {0, 4}};
  auto w = s.apply(r, adv);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("channel 9 is not advertised"), std::string::npos);
  EXPECT_NE(w[1].find("subscription id 0 is already in use"), std::string::npos);
  EXPECT_EQ(s.of_channel(3), (std::vector<uint32_t>{0}));
  EXPECT_EQ(s.of_channel(4), (std::vector<uint32_t>{1}));
  ClientRequest u;
  u.kind = ClientRequest::unsubscribe;
  u.subscription_ids = {1, 5};
  w = s.apply(u, adv);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("subscription id 5 is not subscribed"), std::string::npos);
  EXPECT_TRUE(s.of_channel(4).empty());
  s.forget_channel(3);
  EXPECT_EQ(s.size(), 0u);
}

TEST(FoxgloveScene, FieldEndZonesAndPlayersFollowTheRulesAndTheMessage) {
  SceneOptions o;
  o.rules.field_length = 6.0;
  o.rules.field_width = 4.0;
  o.rules.symmetric.line_x = 2.0;
  game::Hull robot_hull;
  robot_hull.half_length = 0.4;
  robot_hull.half_width = 0.2;
  robot_hull.offset = 0.1;
  o.hulls["go2"] = robot_hull;
  auto m = sample_trial_state();
  m.game = "symmetric";
  m.robot_role = "player0";
  m.robot.position[0] = 1.0f, m.robot.position[1] = -0.5f;
  m.robot.yaw = float(M_PI / 2);
  m.robot_wins = 3, m.human_wins = 2;

  Json scene = scene_update(m, o);
  EXPECT_EQ(shape_mismatch(scene_update_schema(), scene, "scene"), "");
  const Json* field = entity(scene, "field");
  ASSERT_NE(field, nullptr);
  const Json& outline = (*field)["lines"][0];
  EXPECT_EQ(outline["type"], 1);
  ASSERT_EQ(outline["points"].size(), 4u);
  EXPECT_DOUBLE_EQ(outline["points"][0]["x"].get<double>(), -3.0);
  EXPECT_DOUBLE_EQ(outline["points"][2]["y"].get<double>(), 2.0);
  // Symmetric: both end zones, beyond x = +-2 to the field's ends.
  ASSERT_EQ((*field)["cubes"].size(), 2u);
  EXPECT_DOUBLE_EQ((*field)["cubes"][0]["pose"]["position"]["x"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ((*field)["cubes"][0]["size"]["x"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ((*field)["cubes"][1]["pose"]["position"]["x"].get<double>(), -2.5);
  EXPECT_EQ((*field)["lines"][1]["points"].size(), 6u) << "centre line and two touchdown lines";

  const Json* robot = entity(scene, "robot");
  ASSERT_NE(robot, nullptr);
  const Json& box = (*robot)["cubes"][0];
  EXPECT_NEAR(box["pose"]["position"]["x"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(box["pose"]["position"]["y"].get<double>(), -0.5 + 0.1, 1e-6) << "the hull's offset ahead, yaw 90 deg";
  EXPECT_NEAR(box["pose"]["orientation"]["z"].get<double>(), std::sin(M_PI / 4), 1e-6);
  EXPECT_DOUBLE_EQ(box["size"]["x"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(box["size"]["y"].get<double>(), 0.4);
  EXPECT_EQ((*robot)["arrows"].size(), 1u);
  EXPECT_EQ((*robot)["timestamp"]["sec"], m.utime / 1000000);
  EXPECT_EQ((*robot)["timestamp"]["nsec"], (m.utime % 1000000) * 1000);
  const Json* human = entity(scene, "human");
  ASSERT_NE(human, nullptr);
  EXPECT_DOUBLE_EQ((*human)["cubes"][0]["size"]["x"].get<double>(), 0.5) << "the default 0.25 m disc";
  const Json* score = entity(scene, "score");
  ASSERT_NE(score, nullptr);
  EXPECT_NE((*score)["texts"][0]["text"].get<std::string>().find("robot 3 : 2 human"), std::string::npos);

  // The robot's colour is the mode's.
  for (int mode = 0; mode < 3; ++mode) {
    m.filter.mode = int8_t(mode);
    Json s = scene_update(m, o);
    EXPECT_DOUBLE_EQ((*entity(s, "robot"))["cubes"][0]["color"]["g"].get<double>(), o.mode_rgba[size_t(mode)][1]);
    EXPECT_NE((*entity(s, "score"))["texts"][0]["text"].get<std::string>().find(mode_name(mode)), std::string::npos);
  }
  // Asymmetric: one end zone, the attacker's, beyond target_x.
  m.game = "asymmetric";
  Json a = scene_update(m, o);
  ASSERT_EQ((*entity(a, "field"))["cubes"].size(), 1u);
  const double x1 = o.rules.asymmetric.center_x + 3.0, tx = o.rules.asymmetric.target_x;
  EXPECT_NEAR((*entity(a, "field"))["cubes"][0]["pose"]["position"]["x"].get<double>(), 0.5 * (tx + x1), 1e-9);
}

TEST(FoxgloveScene, FilterSampleIsFlatAndPlottable) {
  auto m = sample_trial_state();
  m.filter.mode = s2c_lcm::filter_record_t::MODE_PROJECTED;
  m.filter.q_hat = 0.25f;
  m.filter.value = std::nanf("");
  m.interventions = 4;
  Json f = filter_sample(m);
  EXPECT_EQ(shape_mismatch(filter_sample_schema(), f, "filter"), "");
  EXPECT_EQ(f["q_hat"], 0.25);
  EXPECT_EQ(f["value"], "NaN");
  EXPECT_EQ(f["mode"], 1);
  EXPECT_EQ(f["mode_name"], "projected");
  EXPECT_EQ(f["interventions"], 4);
  EXPECT_EQ(f["tick"], m.tick);
  for (auto it = f.begin(); it != f.end(); ++it) EXPECT_FALSE(it.value().is_structured()) << it.key();
}

// ---- the server, with a WebSocket client written here ----------------------

namespace {

// A minimal client: the opening handshake, masked text frames out, frames in.
class RawClient {
 public:
  RawClient(uint16_t port, const std::string& protocol, int rcvbuf = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    timeval tv{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return;
    std::string req = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n";
    if (!protocol.empty()) req += "Sec-WebSocket-Protocol: " + protocol + "\r\n";
    req += "\r\n";
    send_all(req);
    while (in_.find("\r\n\r\n") == std::string::npos && fill()) {
    }
    const size_t end = in_.find("\r\n\r\n");
    if (end == std::string::npos) return;
    response_ = in_.substr(0, end);
    in_.erase(0, end + 4);
  }
  ~RawClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  const std::string& response() const { return response_; }

  void send_text(const std::string& text) {
    std::string f;
    f.push_back(char(0x81));
    if (text.size() < 126) {
      f.push_back(char(0x80 | text.size()));
    } else {
      f.push_back(char(0x80 | 126));
      f.push_back(char(text.size() >> 8));
      f.push_back(char(text.size() & 0xff));
    }
    const char mask[4] = {0x12, 0x34, 0x56, 0x78};
    f.append(mask, 4);
    for (size_t i = 0; i < text.size(); ++i) f.push_back(char(text[i] ^ mask[i % 4]));
    send_all(f);
  }

  // The next frame: opcode and payload (opcode -1: the connection ended).
  std::pair<int, std::string> next() {
    for (;;) {
      if (in_.size() >= 2) {
        const int op = uint8_t(in_[0]) & 0x0f;
        uint64_t len = uint8_t(in_[1]) & 0x7f;
        size_t head = 2;
        if (len == 126 && in_.size() >= 4) len = (uint64_t(uint8_t(in_[2])) << 8) | uint8_t(in_[3]), head = 4;
        else if (len == 127 && in_.size() >= 10) len = be64(2), head = 10;
        if ((len < 126 || head > 2) && in_.size() >= head + len) {
          std::string payload = in_.substr(head, len);
          in_.erase(0, head + len);
          return {op, payload};
        }
      }
      if (!fill()) return {-1, ""};
    }
  }
  // The next text frame parsed as JSON (null when the connection ended).
  Json next_json() {
    for (;;) {
      auto [op, p] = next();
      if (op == -1) return nullptr;
      if (op == 1) return Json::parse(p);
    }
  }

 private:
  uint64_t be64(size_t at) const {
    uint64_t v = 0;
    for (size_t i = 0; i < 8; ++i) v = (v << 8) | uint8_t(in_[at + i]);
    return v;
  }
  void send_all(const std::string& s) {
    size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return;
      off += size_t(n);
    }
  }
  bool fill() {
    char buf[65536];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) return false;
    in_.append(buf, size_t(n));
    return true;
  }
  int fd_ = -1;
  std::string in_, response_;
};

ServerOptions quiet_options(std::vector<std::string>* log = nullptr) {
  ServerOptions o;
  o.port = 0;
  o.log = [log](const std::string& l) {
    if (log) log->push_back(l);
  };
  return o;
}

template <class F>
bool wait_for(F f, int ms = 5000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (!f()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

TEST(FoxgloveServer, AdvertisesWhatItSeesAndAnswersBadRequestsWithAStatus) {
  comm::Bus bus("memq://");
  Server server(bus, quiet_options());
  bus.publish(comm::channel::kTrialState, sample_trial_state());
  bus.drain();
  ASSERT_TRUE(wait_for([&] { return server.stats().channels == 3; }));

  RawClient c(server.port(), kSubprotocol);
  EXPECT_NE(c.response().find(" 101 "), std::string::npos) << c.response();
  EXPECT_NE(c.response().find("foxglove.websocket.v1"), std::string::npos) << c.response();
  Json info = c.next_json();
  EXPECT_EQ(info["op"], "serverInfo");
  Json adv = c.next_json();
  ASSERT_EQ(adv["op"], "advertise");
  std::map<std::string, Json> by_topic;
  for (const auto& ch : adv["channels"]) by_topic[ch["topic"]] = ch;
  ASSERT_EQ(by_topic.size(), 3u);
  EXPECT_EQ(by_topic["TRIAL_STATE"]["schemaName"], "trial_state_t");
  EXPECT_EQ(Json::parse(by_topic["TRIAL_STATE"]["schema"].get<std::string>()), comm::json_schema("trial_state_t"));
  EXPECT_EQ(by_topic["/s2c/scene"]["schemaName"], "foxglove.SceneUpdate");
  EXPECT_EQ(by_topic["/s2c/filter"]["schemaName"], "s2c.FilterSample");

  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":9,"channelId":12345}]})");
  Json st = c.next_json();
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 1);
  EXPECT_NE(st["message"].get<std::string>().find("channel 12345 is not advertised"), std::string::npos);
  c.send_text(R"({"op":"setParameters","parameters":[]})");
  st = c.next_json();
  EXPECT_EQ(st["level"], 2);
  EXPECT_NE(st["message"].get<std::string>().find("not offered"), std::string::npos);

  // Subscribed: the channel's latest message at once (the one that made it
  // known, which no client could have subscribed to yet), then the next
  // TRIAL_STATE as it comes, each as its JSON line under our id.
  const uint32_t ts_id = by_topic["TRIAL_STATE"]["id"];
  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":)" + std::to_string(ts_id) + "}]}");
  {
    auto [op, frame] = c.next();
    ASSERT_EQ(op, 2) << "no latest message on subscribing";
    EXPECT_EQ(uint8_t(frame[0]), 1);
    EXPECT_EQ(le(frame, 1, 4), 4u);
    EXPECT_EQ(frame.substr(13), comm::json_line(comm::to_json(sample_trial_state())));
  }
  c.send_text(R"({"op":"unsubscribe","subscriptionIds":[77]})");
  st = c.next_json();  // the warning proves both requests were taken
  EXPECT_NE(st["message"].get<std::string>().find("77 is not subscribed"), std::string::npos);
  auto m = sample_trial_state();
  m.tick = 999;
  bus.publish(comm::channel::kTrialState, m);
  bus.drain();
  {
    auto [op, frame] = c.next();
    ASSERT_EQ(op, 2);
    EXPECT_EQ(uint8_t(frame[0]), 1);
    EXPECT_EQ(le(frame, 1, 4), 4u);
    EXPECT_EQ(frame.substr(13), comm::json_line(comm::to_json(m)));
  }
  // A derived channel starts from the latest TRIAL_STATE too.
  const uint32_t scene_id = by_topic["/s2c/scene"]["id"];
  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":)" + std::to_string(scene_id) + "}]}");
  {
    auto [op, frame] = c.next();
    ASSERT_EQ(op, 2) << "no latest scene on subscribing";
    EXPECT_EQ(le(frame, 1, 4), 5u);
    EXPECT_EQ(frame.substr(13), comm::json_line(scene_update(m, quiet_options().scene)));
  }
  EXPECT_EQ(server.stats().bad_requests, 3);
}

TEST(FoxgloveServer, RefusesAClientWithoutTheSubprotocol) {
  comm::Bus bus("memq://");
  std::vector<std::string> log;
  Server server(bus, quiet_options(&log));
  RawClient c(server.port(), "");
  EXPECT_EQ(c.response().find(" 101 "), std::string::npos) << c.response();
  EXPECT_EQ(server.stats().accepted, 0);
}

TEST(FoxgloveServer, DropsAClientThatStopsReadingAndNotTheBus) {
  comm::Bus bus("memq://");
  std::vector<std::string> log;
  ServerOptions o = quiet_options(&log);
  o.queue_bytes = 64 * 1024;
  Server server(bus, o);
  bus.publish(comm::channel::kTrialState, sample_trial_state());
  bus.drain();
  ASSERT_TRUE(wait_for([&] { return server.stats().channels == 3; }));
  RawClient stalled(server.port(), kSubprotocol, 4096);
  ASSERT_NE(stalled.response().find(" 101 "), std::string::npos);
  stalled.next_json();
  Json adv = stalled.next_json();
  std::string subs;
  for (const auto& ch : adv["channels"])
    subs += std::string(subs.empty() ? "" : ",") + "{\"id\":" + std::to_string(ch["id"].get<int>()) +
            ",\"channelId\":" + std::to_string(ch["id"].get<int>()) + "}";
  stalled.send_text(R"({"op":"subscribe","subscriptions":[)" + subs + "]}");
  stalled.send_text(R"({"op":"unsubscribe","subscriptionIds":[999]})");
  stalled.next_json();  // subscribed; from now on it reads nothing
  auto m = sample_trial_state();
  int64_t published = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (server.stats().dropped_slow == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
    for (int i = 0; i < 100; ++i, ++published) {
      m.tick = published;
      ASSERT_TRUE(bus.publish(comm::channel::kTrialState, m));
    }
    bus.drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto st = server.stats();
  EXPECT_EQ(st.dropped_slow, 1);
  EXPECT_EQ(st.clients, 0);
  bool logged = false;
  for (const auto& l : log) logged = logged || l.find("dropped: queue full") != std::string::npos;
  EXPECT_TRUE(logged);
  // Still serving: a new client connects and is advertised to.
  RawClient next(server.port(), kSubprotocol);
  EXPECT_EQ(next.next_json()["op"], "serverInfo");
}

// BUS_CLIENTS from the Foxglove server: a report when a client connects,
// its topics once it subscribed, its queue and lag growing once it stops
// reading, a report when it is gone; its own reports are not advertised.
TEST(FoxgloveServer, PublishesItsClientsOnBusClients) {
  comm::Bus bus("memq://");
  std::mutex mu;
  std::vector<s2c_lcm::bus_clients_t> reports;
  bus.subscribe<s2c_lcm::bus_clients_t>(comm::channel::kBusClients,
                                        [&](const s2c_lcm::bus_clients_t& m, const comm::MessageInfo&) {
                                          std::lock_guard<std::mutex> l(mu);
                                          reports.push_back(m);
                                        });
  auto latest = [&]() -> std::optional<s2c_lcm::bus_clients_t> {
    bus.drain();
    std::lock_guard<std::mutex> l(mu);
    if (reports.empty()) return std::nullopt;
    return reports.back();
  };
  ServerOptions o = quiet_options();
  o.queue_bytes = 64 << 20;
  o.status_ms = 100;
  Server server(bus, o);
  bus.publish(comm::channel::kTrialState, sample_trial_state());
  bus.drain();
  ASSERT_TRUE(wait_for([&] { return server.stats().channels == 3; }));
  ASSERT_TRUE(wait_for([&] {
    auto r = latest();
    return r && r->clients.empty();
  }));
  EXPECT_EQ(latest()->server, "foxglove");
  EXPECT_EQ(latest()->listen, server.address());
  {
    RawClient c(server.port(), kSubprotocol, 4096);
    c.next_json();
    Json adv = c.next_json();
    uint32_t ts_id = 0;
    for (const auto& ch : adv["channels"])
      if (ch["topic"] == "TRIAL_STATE") ts_id = ch["id"];
    ASSERT_NE(ts_id, 0u);
    c.send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":)" + std::to_string(ts_id) + "}]}");
    c.send_text(R"({"op":"unsubscribe","subscriptionIds":[999]})");
    c.next_json();  // the warning: both requests were taken; from now on it reads nothing
    ASSERT_TRUE(wait_for([&] {
      auto r = latest();
      return r && r->clients.size() == 1 && r->clients[0].channels.size() == 1;
    }));
    auto r = latest();
    EXPECT_EQ(r->clients[0].channels[0], "TRIAL_STATE");
    EXPECT_EQ(r->clients[0].refused, 1);
    EXPECT_EQ(r->clients[0].queue_limit, o.queue_bytes);
    EXPECT_EQ(r->accepted, 1);
    // Unread, while TRIAL_STATEs keep coming (4 KB each, ~8 MB/s): once the
    // sockets are full, websocketpp's write in progress stalls and what comes
    // after it waits in its queue, ever older. (A message already taken
    // for the stalled write is not seen: the lag is that of the queue behind it.)
    auto m = sample_trial_state();
    m.method = std::string(4000, 'x');
    bool behind = false;
    const auto t0 = std::chrono::steady_clock::now();
    while (!behind && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
      for (int i = 0; i < 10; ++i) bus.publish(comm::channel::kTrialState, m);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      auto x = latest();
      behind = x && x->clients.size() == 1 && x->clients[0].queue_bytes > 0 && x->clients[0].lag_ms >= 300;
    }
    ASSERT_TRUE(behind) << "the unread client's lag reaches 300 ms";
    EXPECT_GT(latest()->clients[0].sent, 0);
    EXPECT_LE(latest()->clients[0].queue_bytes, o.queue_bytes);
  }
  ASSERT_TRUE(wait_for([&] {
    auto r = latest();
    return r && r->clients.empty();
  })) << "a report once the client is gone";
  EXPECT_EQ(server.stats().channels, 3) << "its own BUS_CLIENTS are not advertised";
}

TEST(FoxgloveServer, BadOptionsNameTheirFlag) {
  comm::Bus bus("memq://");
  Server taken(bus, quiet_options());
  struct Case {
    int64_t port;
    std::string listen, flag;
  };
  for (const Case& c : std::vector<Case>{{70000, "127.0.0.1", "--port"},
                                         {-1, "127.0.0.1", "--port"},
                                         {0, "field-pc", "--listen"},
                                         {0, "127.0.0.1:80", "--listen"},
                                         {int64_t(taken.port()), "127.0.0.1", "--port"}}) {
    ServerOptions o = quiet_options();
    o.port = c.port;
    o.listen = c.listen;
    try {
      Server s(bus, o);
      ADD_FAILURE() << c.port << " " << c.listen << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.flag), std::string::npos) << e.what();
    }
  }
}
