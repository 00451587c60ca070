#include "backend/foxglove/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace s2c::foxglove {

namespace {

using comm::float_json;

constexpr double kLineWidth = 0.05;      // painted lines (m), as sim::World draws them
constexpr double kPlayerHeight = 0.3;    // the boxes' height (m)
constexpr double kArrowLength = 0.45;    // heading arrow (m)

Json rgba(const Rgba& c, double alpha_scale = 1.0) {
  return Json{{"r", c[0]}, {"g", c[1]}, {"b", c[2]}, {"a", c[3] * alpha_scale}};
}

Json vec3(double x, double y, double z) { return Json{{"x", x}, {"y", y}, {"z", z}}; }

// Foxglove's quaternion is x, y, z, w.
Json quat_xyzw(double w, double x, double y, double z) { return Json{{"x", x}, {"y", y}, {"z", z}, {"w", w}}; }

Json pose(double x, double y, double z, const Json& orientation) {
  return Json{{"position", vec3(x, y, z)}, {"orientation", orientation}};
}

Json identity() { return pose(0, 0, 0, quat_xyzw(1, 0, 0, 0)); }

Json time_of(int64_t utime) {
  if (utime < 0) utime = 0;
  return Json{{"sec", utime / 1000000}, {"nsec", (utime % 1000000) * 1000}};
}

Json entity(const std::string& id, const s2c_lcm::trial_state_t& m, const SceneOptions& o) {
  return Json{{"timestamp", time_of(m.utime)}, {"frame_id", o.frame_id},  {"id", id},
              {"lifetime", time_of(0)},        {"frame_locked", false},   {"metadata", Json::array()},
              {"arrows", Json::array()},       {"cubes", Json::array()},  {"spheres", Json::array()},
              {"cylinders", Json::array()},    {"lines", Json::array()},  {"triangles", Json::array()},
              {"texts", Json::array()},        {"models", Json::array()}};
}

Json line(int type, const std::vector<std::array<double, 2>>& pts, const Rgba& c) {
  Json points = Json::array();
  for (const auto& p : pts) points.push_back(vec3(p[0], p[1], 0.005));
  return Json{{"type", type},   {"pose", identity()},  {"thickness", kLineWidth}, {"scale_invariant", false},
              {"points", points}, {"color", rgba(c)}, {"colors", Json::array()}, {"indices", Json::array()}};
}

Json flat_box(double x0, double x1, double y0, double y1, const Rgba& c, double alpha) {
  return Json{{"pose", pose(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.001, quat_xyzw(1, 0, 0, 0))},
              {"size", vec3(x1 - x0, y1 - y0, 0.002)},
              {"color", rgba(c, alpha)}};
}

game::Hull hull_of(const SceneOptions& o, const std::string& model) {
  auto it = o.hulls.find(model);
  if (it != o.hulls.end()) return it->second;
  if (model == "human") {
    game::Hull h;
    h.half_length = h.half_width = h.offset = 0;
    h.radius = 0.25;
    return h;
  }
  return game::Hull{};
}

// A player: its footprint box (the hull's rectangle grown by its radius) and
// a heading arrow, at the pose of the message.
Json player(const std::string& id, const s2c_lcm::player_state_t& p, const game::Hull& hull, const Rgba& c,
            const s2c_lcm::trial_state_t& m, const SceneOptions& o) {
  Json e = entity(id, m, o);
  const double yaw = std::isfinite(p.yaw) ? p.yaw : 0.0;
  const double half_yaw = 0.5 * yaw;
  const Json heading = quat_xyzw(std::cos(half_yaw), 0, 0, std::sin(half_yaw));
  const game::Vec2 base{std::isfinite(p.position[0]) ? p.position[0] : 0.0,
                        std::isfinite(p.position[1]) ? p.position[1] : 0.0};
  const game::Vec2 centre = base + game::rotate({hull.offset, 0}, yaw);
  e["cubes"].push_back(Json{{"pose", pose(centre.x, centre.y, 0.5 * kPlayerHeight, heading)},
                            {"size", vec3(2 * (hull.half_length + hull.radius), 2 * (hull.half_width + hull.radius),
                                          kPlayerHeight)},
                            {"color", rgba(c)}});
  e["arrows"].push_back(Json{{"pose", pose(base.x, base.y, kPlayerHeight + 0.05, heading)},
                             {"shaft_length", kArrowLength * 0.7},
                             {"shaft_diameter", 0.04},
                             {"head_length", kArrowLength * 0.3},
                             {"head_diameter", 0.1},
                             {"color", rgba(c)}});
  return e;
}

std::string score_text(const s2c_lcm::trial_state_t& m) {
  char b[256];
  std::snprintf(b, sizeof b, "robot %d : %d human  (draws %d, %d played)  round %d  %s  filter %s", m.robot_wins,
                m.human_wins, m.draws, m.rounds_played, m.round_id, m.method.c_str(), mode_name(m.filter.mode));
  return b;
}

Json number_schema() { return Json{{"type", "number"}}; }
Json integer_schema() { return Json{{"type", "integer"}}; }
Json object_schema(std::initializer_list<std::pair<const char*, Json>> props) {
  Json p = Json::object(), req = Json::array();
  for (const auto& [k, v] : props) {
    p[k] = v;
    req.push_back(k);
  }
  return Json{{"type", "object"}, {"properties", p}, {"required", req}};
}
Json array_of(const Json& item) { return Json{{"type", "array"}, {"items", item}}; }

}  // namespace

const char* mode_name(int mode) {
  switch (mode) {
    case s2c_lcm::filter_record_t::MODE_PASS: return "pass";
    case s2c_lcm::filter_record_t::MODE_PROJECTED: return "projected";
    case s2c_lcm::filter_record_t::MODE_FALLBACK: return "fallback";
    default: return "unknown";
  }
}


Json scene_update(const s2c_lcm::trial_state_t& m, const SceneOptions& o) {
  game::Rules rules = o.rules;
  if (m.game == "symmetric" || m.game == "asymmetric") rules.variant = m.game;
  const int robot = std::max(0, game::role_seat(m.robot_role));  // seat 0 when the role is unknown
  const int mode = m.filter.mode >= 0 && m.filter.mode <= 2 ? m.filter.mode : 0;
  const Rgba white{1, 1, 1, 1}, grey{0.75, 0.75, 0.75, 1};

  Json field = entity("field", m, o);
  const double x0 = rules.xmin(), x1 = rules.xmax(), y0 = rules.ymin(), y1 = rules.ymax();
  field["lines"].push_back(line(1, {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, white));  // LINE_LOOP
  std::vector<std::array<double, 2>> marks{{rules.center_x(), y0}, {rules.center_x(), y1}};
  for (int p = 0; p < 2; ++p) {
    const int dir = rules.goal_direction(p);
    if (dir == 0) continue;
    const double gx = rules.goal_x(p);
    marks.push_back({gx, y0});
    marks.push_back({gx, y1});
    const Rgba& c = p == robot ? o.mode_rgba[0] : o.human_rgba;
    field["cubes"].push_back(dir > 0 ? flat_box(gx, x1, y0, y1, c, 0.3) : flat_box(x0, gx, y0, y1, c, 0.3));
  }
  field["lines"].push_back(line(2, marks, grey));  // LINE_LIST: centre and touchdown lines

  const std::string robot_model = m.robot_model.empty() ? "planar" : m.robot_model;
  Json score = entity("score", m, o);
  score["texts"].push_back(Json{{"pose", pose(rules.center_x(), y1 + 0.4, 0.3, quat_xyzw(1, 0, 0, 0))},
                                {"billboard", true},
                                {"font_size", 0.25},
                                {"scale_invariant", false},
                                {"color", rgba(white)},
                                {"text", score_text(m)}});

  Json entities = Json::array();
  entities.push_back(std::move(field));
  entities.push_back(player("robot", m.robot, hull_of(o, robot_model), o.mode_rgba[size_t(mode)], m, o));
  entities.push_back(player("human", m.human, hull_of(o, "human"), o.human_rgba, m, o));
  entities.push_back(std::move(score));
  return Json{{"deletions", Json::array()}, {"entities", std::move(entities)}};
}

Json scene_update_schema() {
  const Json vec = object_schema({{"x", number_schema()}, {"y", number_schema()}, {"z", number_schema()}});
  const Json quat = object_schema(
      {{"x", number_schema()}, {"y", number_schema()}, {"z", number_schema()}, {"w", number_schema()}});
  const Json pose_s = object_schema({{"position", vec}, {"orientation", quat}});
  const Json color = object_schema(
      {{"r", number_schema()}, {"g", number_schema()}, {"b", number_schema()}, {"a", number_schema()}});
  const Json time = object_schema({{"sec", integer_schema()}, {"nsec", integer_schema()}});
  const Json any_object = Json{{"type", "object"}};
  const Json cube = object_schema({{"pose", pose_s}, {"size", vec}, {"color", color}});
  const Json arrow = object_schema({{"pose", pose_s},
                                    {"shaft_length", number_schema()},
                                    {"shaft_diameter", number_schema()},
                                    {"head_length", number_schema()},
                                    {"head_diameter", number_schema()},
                                    {"color", color}});
  const Json line_s = object_schema({{"type", Json{{"type", "integer"}, {"enum", {0, 1, 2}},
                                                   {"description", "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"}}},
                                     {"pose", pose_s},
                                     {"thickness", number_schema()},
                                     {"scale_invariant", Json{{"type", "boolean"}}},
                                     {"points", array_of(vec)},
                                     {"color", color},
                                     {"colors", array_of(color)},
                                     {"indices", array_of(integer_schema())}});
  const Json text = object_schema({{"pose", pose_s},
                                   {"billboard", Json{{"type", "boolean"}}},
                                   {"font_size", number_schema()},
                                   {"scale_invariant", Json{{"type", "boolean"}}},
                                   {"color", color},
                                   {"text", Json{{"type", "string"}}}});
  const Json ent = object_schema({{"timestamp", time},
                                  {"frame_id", Json{{"type", "string"}}},
                                  {"id", Json{{"type", "string"}}},
                                  {"lifetime", time},
                                  {"frame_locked", Json{{"type", "boolean"}}},
                                  {"metadata", array_of(any_object)},
                                  {"arrows", array_of(arrow)},
                                  {"cubes", array_of(cube)},
                                  {"spheres", array_of(any_object)},
                                  {"cylinders", array_of(any_object)},
                                  {"lines", array_of(line_s)},
                                  {"triangles", array_of(any_object)},
                                  {"texts", array_of(text)},
                                  {"models", array_of(any_object)}});
  const Json deletion = object_schema({{"timestamp", time},
                                       {"type", Json{{"type", "integer"}, {"enum", {0, 1}}}},
                                       {"id", Json{{"type", "string"}}}});
  Json s = object_schema({{"deletions", array_of(deletion)}, {"entities", array_of(ent)}});
  Json out{{"title", kSceneSchemaName}};
  for (auto it = s.begin(); it != s.end(); ++it) out[it.key()] = it.value();
  return out;
}

Json filter_sample(const s2c_lcm::trial_state_t& m) {
  return Json{{"utime", m.utime},
              {"round_id", m.round_id},
              {"tick", m.tick},
              {"clock_s", float_json(m.clock_s)},
              {"q_hat", float_json(m.filter.q_hat)},
              {"value", float_json(m.filter.value)},
              {"threshold", float_json(m.filter.threshold)},
              {"correction", float_json(m.filter.correction)},
              {"mode", int(m.filter.mode)},
              {"mode_name", mode_name(m.filter.mode)},
              {"iterations", int(m.filter.iterations)},
              {"interventions", m.interventions}};
}

Json filter_sample_schema() {
  // A float as comm::float_json writes it: a number, or "NaN", "Infinity", "-Infinity".
  const Json f = Json{{"type", Json::array({"number", "string"})},
                      {"description", "float32; non-finite: \"NaN\", \"Infinity\" or \"-Infinity\""}};
  Json s = object_schema({{"utime", integer_schema()},
                          {"round_id", integer_schema()},
                          {"tick", integer_schema()},
                          {"clock_s", f},
                          {"q_hat", f},
                          {"value", f},
                          {"threshold", f},
                          {"correction", f},
                          {"mode", Json{{"type", "integer"}, {"description", "0 pass, 1 projected, 2 fallback"}}},
                          {"mode_name", Json{{"type", "string"}}},
                          {"iterations", integer_schema()},
                          {"interventions", integer_schema()}});
  Json out{{"title", kFilterSchemaName}};
  for (auto it = s.begin(); it != s.end(); ++it) out[it.key()] = it.value();
  return out;
}

}  // namespace s2c::foxglove
