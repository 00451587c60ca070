#include <sstream>

#include "backend/base/error.h"
#include "ui/config.h"

namespace s2c::ui {
namespace {

std::vector<double> numbers(const std::string& flag, const std::string& key, const std::string& v) {
  std::vector<double> out;
  std::stringstream ss(v);
  std::string part;
  while (std::getline(ss, part, ':')) {
    try {
      size_t used = 0;
      out.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw_input("--skin " + flag, key, v, "expected numbers separated by ':'");
    }
  }
  return out;
}

bool is_target(const std::string& k) {
  return k == "robot" || k == "human" || k == "venue" || k == "player0" || k == "player1";
}

}  // namespace

SkinSpec parse_skin_flag(const std::string& text) {
  SkinSpec s;
  if (text.find('=') == std::string::npos) {
    s.file = text;
    return s;
  }
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    auto eq = item.find('=');
    if (eq == std::string::npos)
      throw_input("--skin " + text, "part", item, "expected key=value");
    std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (is_target(k)) {
      s.target = k;
      s.file = v;
    } else if (k == "target") {
      if (!is_target(v))
        throw_input("--skin " + text, "target", v, "expected robot, human, venue, player0 or player1");
      s.target = v;
    } else if (k == "file") {
      s.file = v;
    } else if (k == "scale") {
      s.scale = numbers(text, k, v);
      if (s.scale.size() != 1 && s.scale.size() != 3)
        throw_input("--skin " + text, k, v, "expected 1 or 3 numbers");
      for (double x : s.scale)
        if (!(x > 0)) throw_input("--skin " + text, k, v, "expected positive scales");
    } else if (k == "offset" || k == "rotation") {
      auto n = numbers(text, k, v);
      if (n.size() != 3) throw_input("--skin " + text, k, v, "expected 3 numbers x:y:z");
      (k == "offset" ? s.offset : s.rotation) = n;
    } else if (k == "rgba") {
      s.rgba = numbers(text, k, v);
      if (s.rgba.size() != 3 && s.rgba.size() != 4)
        throw_input("--skin " + text, k, v, "expected r:g:b or r:g:b:a");
      for (double x : s.rgba)
        if (x < 0 || x > 1) throw_input("--skin " + text, k, v, "expected values in [0, 1]");
    } else if (k == "hide") {
      if (v == "1" || v == "true" || v == "yes") s.hide_primitives = true;
      else if (v == "0" || v == "false" || v == "no") s.hide_primitives = false;
      else throw_input("--skin " + text, k, v, "expected true or false");
    } else {
      throw_input("--skin " + text, "key", k,
                  "expected target, file, scale, offset, rotation, rgba, hide (or robot=FILE ...)");
    }
  }
  if (s.file.empty()) throw_input("--skin " + text, "file", "", "expected a mesh file");
  return s;
}

}  // namespace s2c::ui
