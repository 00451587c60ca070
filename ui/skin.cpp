#include "ui/skin.h"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tinyxml2.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>

#include "backend/base/error.h"
#include "backend/base/fileio.h"

namespace s2c::ui {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(7);
  s << x;
  return s.str();
}

void check_size(const SkinSpec& spec, const char* field, const std::vector<double>& v,
                std::vector<size_t> allowed) {
  for (size_t n : allowed)
    if (v.size() == n) return;
  std::string want;
  for (size_t i = 0; i < allowed.size(); ++i)
    want += (i ? " or " : "") + std::to_string(allowed[i]);
  throw_input("skin " + spec.file, field, std::to_string(v.size()) + " numbers",
              "expected " + want + " numbers");
}

// Rotation matrix (row-major) of intrinsic XYZ Euler angles in degrees.
std::array<double, 9> euler_xyz(const std::vector<double>& deg) {
  const double k = M_PI / 180.0;
  double cx = std::cos(deg[0] * k), sx = std::sin(deg[0] * k);
  double cy = std::cos(deg[1] * k), sy = std::sin(deg[1] * k);
  double cz = std::cos(deg[2] * k), sz = std::sin(deg[2] * k);
  // R = Rx * Ry * Rz
  return {cy * cz,
          -cy * sz,
          sy,
          sx * sy * cz + cx * sz,
          -sx * sy * sz + cx * cz,
          -sx * cy,
          -cx * sy * cz + sx * sz,
          cx * sy * sz + sx * cz,
          cx * cy};
}

}  // namespace

MeshData load_mesh(const SkinSpec& spec) {
  if (spec.file.empty()) throw InputError("skin: file = '': expected a mesh file");
  if (!file_exists(spec.file))
    throw InputError(spec.file + ": skin mesh file not found");
  check_size(spec, "scale", spec.scale, {1, 3});
  check_size(spec, "offset", spec.offset, {3});
  check_size(spec, "rotation", spec.rotation, {3});
  if (!spec.rgba.empty()) check_size(spec, "rgba", spec.rgba, {3, 4});

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      spec.file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                     aiProcess_PreTransformVertices | aiProcess_SortByPType |
                     aiProcess_FindDegenerates);
  if (!scene || !scene->mRootNode)
    throw InputError(spec.file + ": assimp cannot read the mesh: " +
                     std::string(importer.GetErrorString()));
  MeshData out;
  const double s[3] = {spec.scale[0], spec.scale.size() == 3 ? spec.scale[1] : spec.scale[0],
                       spec.scale.size() == 3 ? spec.scale[2] : spec.scale[0]};
  const auto R = euler_xyz(spec.rotation);
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int base = out.vertex_count();
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      double q[3] = {p.x * s[0], p.y * s[1], p.z * s[2]};
      for (int r = 0; r < 3; ++r)
        out.vertices.push_back(
            float(R[3 * r] * q[0] + R[3 * r + 1] * q[1] + R[3 * r + 2] * q[2] + spec.offset[r]));
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) out.faces.push_back(base + int(face.mIndices[k]));
    }
    if (!out.has_material_color && mesh->mMaterialIndex < scene->mNumMaterials) {
      aiColor4D c;
      if (aiGetMaterialColor(scene->mMaterials[mesh->mMaterialIndex], AI_MATKEY_COLOR_DIFFUSE,
                             &c) == AI_SUCCESS) {
        out.rgba = {c.r, c.g, c.b, c.a > 0 ? c.a : 1.f};
        out.has_material_color = true;
      }
    }
  }
  if (out.face_count() == 0 || out.vertex_count() < 4)
    throw InputError(spec.file + ": skin mesh has no triangles (need at least 4 vertices)");
  if (!spec.rgba.empty()) {
    for (size_t i = 0; i < spec.rgba.size(); ++i) out.rgba[i] = float(spec.rgba[i]);
    if (spec.rgba.size() == 3) out.rgba[3] = 1.f;
  }
  return out;
}

std::string skin_body(const SkinSpec& spec, int robot_player) {
  if (spec.target == "venue") return "";
  int p = 0;
  if (spec.target == "robot") p = robot_player;
  else if (spec.target == "human") p = 1 - robot_player;
  else if (spec.target == "player0") p = 0;
  else if (spec.target == "player1") p = 1;
  else
    throw_input("skin " + spec.file, "target", spec.target,
                "expected robot, human, venue, player0 or player1");
  return (p == 0 ? "p0_" : "p1_") + std::string("trunk");
}

namespace {

// The world MJCF parsed, with its <asset> (made when missing) and <worldbody>.
struct WorldDoc {
  tinyxml2::XMLDocument doc;
  tinyxml2::XMLElement* asset = nullptr;
  tinyxml2::XMLElement* worldbody = nullptr;
  WorldDoc(const std::string& xml, const char* what) {
    if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
      throw std::runtime_error(std::string(what) + ": the world MJCF does not parse");
    tinyxml2::XMLElement* root = doc.RootElement();
    asset = root->FirstChildElement("asset");
    if (!asset) asset = root->InsertNewChildElement("asset");
    worldbody = root->FirstChildElement("worldbody");
  }
  std::string text() {
    tinyxml2::XMLPrinter printer;
    doc.Print(&printer);
    return printer.CStr();
  }
};

// Finds <body name=NAME> anywhere below `e`.
tinyxml2::XMLElement* find_body(tinyxml2::XMLElement* e, const std::string& name) {
  for (auto* c = e->FirstChildElement("body"); c; c = c->NextSiblingElement("body")) {
    const char* n = c->Attribute("name");
    if (n && name == n) return c;
    if (auto* r = find_body(c, name)) return r;
  }
  return nullptr;
}

}  // namespace

std::string apply_skins(const std::string& world_xml, const std::vector<SkinSpec>& skins,
                        int robot_player) {
  if (skins.empty()) return world_xml;
  WorldDoc w(world_xml, "apply_skins");
  tinyxml2::XMLElement* asset = w.asset;
  tinyxml2::XMLElement* worldbody = w.worldbody;

  for (size_t k = 0; k < skins.size(); ++k) {
    const SkinSpec& spec = skins[k];
    const std::string body_name = skin_body(spec, robot_player);
    tinyxml2::XMLElement* body = worldbody;
    if (!body_name.empty()) {
      body = find_body(worldbody, body_name);
      if (!body)
        throw_input("skin " + spec.file, "target", spec.target,
                    "the world has no body '" + body_name + "'");
    }
    MeshData mesh = load_mesh(spec);
    std::string mesh_name = "ui_skin_" + std::to_string(k);
    std::ostringstream vs, fs;
    vs.precision(7);
    for (size_t i = 0; i < mesh.vertices.size(); ++i) vs << (i ? " " : "") << mesh.vertices[i];
    for (size_t i = 0; i < mesh.faces.size(); ++i) fs << (i ? " " : "") << mesh.faces[i];
    auto* m = asset->InsertNewChildElement("mesh");
    m->SetAttribute("name", mesh_name.c_str());
    m->SetAttribute("vertex", vs.str().c_str());
    m->SetAttribute("face", fs.str().c_str());

    if (spec.hide_primitives && !body_name.empty())
      for (auto* g = body->FirstChildElement("geom"); g; g = g->NextSiblingElement("geom"))
        g->SetAttribute("group", kHiddenGroup);

    auto* g = body->InsertNewChildElement("geom");
    g->SetAttribute("name", mesh_name.c_str());
    g->SetAttribute("type", "mesh");
    g->SetAttribute("mesh", mesh_name.c_str());
    g->SetAttribute("contype", 0);
    g->SetAttribute("conaffinity", 0);
    g->SetAttribute("group", 1);
    g->SetAttribute("mass", 0);
    g->SetAttribute("rgba", (num(mesh.rgba[0]) + " " + num(mesh.rgba[1]) + " " +
                             num(mesh.rgba[2]) + " " + num(mesh.rgba[3]))
                                .c_str());
    // Geoms inherit a childclass default from the robot template; keep the
    // skin independent of it.
    if (body->Attribute("childclass")) g->SetAttribute("class", "main");
  }
  return w.text();
}

static std::string tag_name(size_t k) { return "ui_tag_" + std::to_string(k); }

std::string apply_tags(const std::string& xml, const std::vector<SceneTag>& tags, int robot_player) {
  if (tags.empty()) return xml;
  WorldDoc w(xml, "scene tags");
  tinyxml2::XMLElement* asset = w.asset;
  tinyxml2::XMLElement* worldbody = w.worldbody;
  auto nums = [](std::initializer_list<double> v) {
    std::string o;
    for (double x : v) o += (o.empty() ? "" : " ") + num(x);
    return o;
  };
  constexpr double kHalfThick = 0.0005;
  for (size_t k = 0; k < tags.size(); ++k) {
    const SceneTag& t = tags[k];
    if (t.side < 2 || t.gray.size() != size_t(t.side) * size_t(t.side))
      throw std::invalid_argument("scene tag " + std::to_string(k) + ": image is not side x side pixels");
    SkinSpec where;
    where.target = t.target == "venue" || t.target == "robot" || t.target == "human" ? t.target : "?";
    where.file = "scene tag " + std::to_string(k);
    const std::string body_name = skin_body(where, robot_player);
    tinyxml2::XMLElement* body = body_name.empty() ? worldbody : find_body(worldbody, body_name);
    if (!body) throw_input(where.file, "target", t.target, "the world has no body '" + body_name + "'");
    const std::string name = tag_name(k);
    auto* tex = asset->InsertNewChildElement("texture");
    tex->SetAttribute("name", name.c_str());
    tex->SetAttribute("type", "2d");
    tex->SetAttribute("builtin", "flat");
    tex->SetAttribute("width", t.side);
    tex->SetAttribute("height", t.side);
    tex->SetAttribute("rgb1", "1 1 1");
    auto* mat = asset->InsertNewChildElement("material");
    mat->SetAttribute("name", name.c_str());
    mat->SetAttribute("texture", name.c_str());
    mat->SetAttribute("specular", 0);
    mat->SetAttribute("shininess", 0);
    mat->SetAttribute("reflectance", 0);
    mat->SetAttribute("emission", 0.3);
    auto* g = body->InsertNewChildElement("geom");
    g->SetAttribute("name", name.c_str());
    g->SetAttribute("type", "box");
    g->SetAttribute("size", nums({0.5 * t.size, 0.5 * t.size, kHalfThick}).c_str());
    g->SetAttribute("pos", nums({t.pos[0], t.pos[1], t.pos[2] - kHalfThick}).c_str());
    g->SetAttribute("euler", nums({0, 0, t.yaw}).c_str());
    g->SetAttribute("material", name.c_str());
    g->SetAttribute("rgba", "1 1 1 1");  // a default class's colour would tint the texture
    g->SetAttribute("contype", 0);
    g->SetAttribute("conaffinity", 0);
    g->SetAttribute("mass", 0);
    g->SetAttribute("group", 1);
    if (body->Attribute("childclass")) g->SetAttribute("class", "main");
  }
  return w.text();
}

void fill_tag_textures(mjModel* m, const std::vector<SceneTag>& tags) {
  for (size_t k = 0; k < tags.size(); ++k) {
    const int id = mj_name2id(m, mjOBJ_TEXTURE, tag_name(k).c_str());
    if (id < 0 || m->tex_width[id] != tags[k].side || m->tex_height[id] != tags[k].side)
      throw std::runtime_error("scene tag " + std::to_string(k) + ": texture missing after compile");
    mjtByte* rgb = m->tex_rgb + m->tex_adr[id];  // a byte address
    for (size_t i = 0; i < tags[k].gray.size(); ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = tags[k].gray[i];
  }
}

}  // namespace s2c::ui
