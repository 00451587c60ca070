#include "backend/sim/world.h"

#include <tinyxml2.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/paths.h"
#include "backend/sim/robots/registry.h"

namespace s2c::sim {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size()))
    s.replace(i, from.size(), to);
}

void parse_or_throw(XMLDocument& doc, const std::string& text, const std::string& file) {
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    std::string msg = doc.ErrorStr() ? doc.ErrorStr() : "malformed XML";
    for (char& c : msg)
      if (c == '\n') c = ' ';
    throw InputError(file + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed MJCF: " + msg);
  }
  XMLElement* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), "mujoco") != 0)
    throw InputError(file + ": MJCF root element must be <mujoco>");
}

XMLElement* child_or_new(XMLDocument& doc, XMLElement* parent, const char* name) {
  XMLElement* e = parent->FirstChildElement(name);
  if (!e) e = parent->InsertNewChildElement(name);
  (void)doc;
  return e;
}

std::string num(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

// A visual-only strip on the floor (no collisions).
void add_strip(XMLElement* worldbody, const std::string& name, double cx, double cy, double hx,
               double hy, const char* material) {
  XMLElement* g = worldbody->InsertNewChildElement("geom");
  g->SetAttribute("name", name.c_str());
  g->SetAttribute("type", "box");
  g->SetAttribute("pos", (num(cx) + " " + num(cy) + " 0.002").c_str());
  g->SetAttribute("size", (num(hx) + " " + num(hy) + " 0.002").c_str());
  g->SetAttribute("material", material);
  g->SetAttribute("contype", 0);
  g->SetAttribute("conaffinity", 0);
  g->SetAttribute("group", 1);
}

const char* kPlayerRgba[2] = {"0.2 0.45 0.95 1", "0.95 0.35 0.25 1"};
// Collision bits: a robot collides with the floor (bit 0) and the other robot,
// never with itself.
const char* kContype[2] = {"2", "4"};
const char* kConaffinity[2] = {"5", "3"};

}  // namespace

std::string assemble_world_xml(const SimConfig& sim, const game::Rules& rules,
                               const std::array<const RobotModel*, 2>& robots,
                               const std::string& assets_root) {
  const std::string root_dir = assets_root.empty() ? assets_dir() : assets_root;
  const std::string field_file = root_dir + "/world/field.xml";
  XMLDocument world;
  parse_or_throw(world, read_file(field_file), field_file);
  XMLElement* root = world.RootElement();
  XMLElement* option = child_or_new(world, root, "option");
  option->SetAttribute("timestep", num(sim.physics_dt).c_str());
  XMLElement* worldbody = child_or_new(world, root, "worldbody");

  // Field markings from the rules: boundary, centre line, touchdown lines.
  const double w = 0.025;  // half width of a painted line (m)
  double x0 = rules.xmin(), x1 = rules.xmax(), y0 = rules.ymin(), y1 = rules.ymax();
  double cx = 0.5 * (x0 + x1), hx = 0.5 * (x1 - x0), hy = 0.5 * (y1 - y0);
  add_strip(worldbody, "boundary_xp", x1, 0, w, hy + w, "boundary");
  add_strip(worldbody, "boundary_xm", x0, 0, w, hy + w, "boundary");
  add_strip(worldbody, "boundary_yp", cx, y1, hx + w, w, "boundary");
  add_strip(worldbody, "boundary_ym", cx, y0, hx + w, w, "boundary");
  add_strip(worldbody, "centre_line", rules.center_x(), 0, 0.5 * w, hy, "line");
  for (int p = 0; p < 2; ++p)
    if (rules.goal_direction(p) != 0)
      add_strip(worldbody, "goal_line_" + std::to_string(p), rules.goal_x(p), 0, w, hy,
                p == 0 ? "goal0" : "goal1");

  const char* sections[] = {"default", "asset", "worldbody", "actuator", "sensor",
                            "contact", "equality", "tendon"};
  for (int p = 0; p < 2; ++p) {
    const std::string file = root_dir + "/" + robots[p]->mjcf_asset();
    std::string text = read_file(file);
    replace_all(text, "{P}", World::prefix(p));
    replace_all(text, "{RGBA}", robots[p]->name() == "human" ? "0.9 0.55 0.2 1" : kPlayerRgba[p]);
    replace_all(text, "{CT}", kContype[p]);
    replace_all(text, "{CA}", kConaffinity[p]);
    for (auto& [k, v] : robots[p]->mjcf_substitutions()) replace_all(text, k, v);
    XMLDocument robot;
    parse_or_throw(robot, text, file);
    for (const char* sec : sections) {
      XMLElement* src = robot.RootElement()->FirstChildElement(sec);
      if (!src) continue;
      XMLElement* dst = child_or_new(world, root, sec);
      for (const XMLNode* n = src->FirstChild(); n; n = n->NextSibling()) {
        if (n->ToComment()) continue;
        dst->InsertEndChild(n->DeepClone(&world));
      }
    }
    for (XMLElement* e = robot.RootElement()->FirstChildElement(); e; e = e->NextSiblingElement()) {
      bool known = false;
      for (const char* sec : sections) known |= std::strcmp(e->Name(), sec) == 0;
      if (!known)
        throw InputError(file + ":" + std::to_string(e->GetLineNum()) + ": element <" + e->Name() +
                         "> is not allowed in a robot template (allowed: default, asset, "
                         "worldbody, actuator, sensor, contact, equality, tendon)");
    }
  }
  tinyxml2::XMLPrinter printer;
  world.Print(&printer);
  return printer.CStr();
}

std::shared_ptr<const World> World::build(const SimConfig& sim, const game::Rules& rules,
                                          const std::string& assets_root) {
  if (std::fabs(sim.control_dt() - rules.control_dt) > 1e-9)
    throw InputError("config: sim.physics_dt x sim.substeps = " + num(sim.control_dt()) +
                     " s but game.control_dt = " + num(rules.control_dt) + " s (they must agree)");
  rules.validate("config");
  std::shared_ptr<World> w(new World());
  w->sim_ = sim;
  w->rules_ = rules;
  for (int p = 0; p < 2; ++p) w->robots_[p] = make_robot_model(sim.player(p), sim.robots);
  w->xml_ = assemble_world_xml(sim, rules, {w->robots_[0].get(), w->robots_[1].get()},
                               assets_root);

  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "touchdown_world.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(w->xml_.size())) != 0)
    throw std::runtime_error("MuJoCo VFS: cannot allocate the world file");
  int idx = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[idx], w->xml_.data(), w->xml_.size());
  char err[1000] = {0};
  w->model_ = mj_loadXML(name, vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!w->model_) {
    std::string e = err;
    for (char& c : e)
      if (c == '\n') c = ' ';
    throw InputError("MJCF: MuJoCo could not compile the world: " + e);
  }
  return w;
}

World::~World() {
  if (model_) mj_deleteModel(model_);
}

}  // namespace s2c::sim
