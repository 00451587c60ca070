// The channels the Foxglove server derives from TRIAL_STATE:
//   /s2c/scene   foxglove.SceneUpdate (JSON): the field's outline, centre and
//                touchdown lines and end zones (from the game config, the
//                message's game picking the variant, as the UI does), both
//                players as boxes with a heading arrow at their pose (the
//                robot coloured by the filter's mode), the score as text;
//   /s2c/filter  s2c.FilterSample: flat numbers for Foxglove's Plot panel
//                (q_hat, value, threshold, correction, mode, interventions).
// Each comes with the JSON Schema of what it writes.
#pragma once

#include <array>
#include <map>
#include <string>

#include "backend/comm/json.h"
#include "backend/comm/messages.h"
#include "backend/game/geometry.h"
#include "backend/game/rules.h"

namespace s2c::foxglove {

using comm::Json;

inline constexpr const char* kSceneTopic = "/s2c/scene";
inline constexpr const char* kSceneSchemaName = "foxglove.SceneUpdate";
inline constexpr const char* kFilterTopic = "/s2c/filter";
inline constexpr const char* kFilterSchemaName = "s2c.FilterSample";

using Rgba = std::array<double, 4>;

struct SceneOptions {
  game::Rules rules;  // field size and lines; TRIAL_STATE's game picks the variant
  // Footprints by player model ("planar", "go2", "human"); a model not here
  // gets the default game::Hull, or a 0.25 m disc for "human".
  std::map<std::string, game::Hull> hulls;
  // The robot's colour per filter mode (pass, projected, fallback): the UI's
  // defaults (ui.colors), which the command takes from the config.
  std::array<Rgba, 3> mode_rgba{Rgba{0.2, 0.45, 0.95, 1}, Rgba{1.0, 0.85, 0.1, 1}, Rgba{1.0, 0.12, 0.1, 1}};
  Rgba human_rgba{0.9, 0.55, 0.2, 1};
  std::string frame_id = "field";
};

// "pass", "projected", "fallback", or "unknown".
const char* mode_name(int mode);
// Player index of the robot for a TRIAL_STATE role, as the UI reads it:
// defender / player1 -> 1, anything else -> 0.
int robot_player(const std::string& role);

// Entities "field", "robot", "human" and "score" of one TRIAL_STATE.
Json scene_update(const s2c_lcm::trial_state_t& m, const SceneOptions& o);
Json scene_update_schema();

Json filter_sample(const s2c_lcm::trial_state_t& m);
Json filter_sample_schema();

}  // namespace s2c::foxglove
