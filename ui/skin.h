// Visual skins: a mesh file in any format assimp reads (OBJ, DAE, glTF, FBX,
// STL, PLY...) replaces the primitive visuals of the robot, the human or the
// venue. The mesh is loaded with assimp, scaled and rotated, and written into
// the world's MJCF as inline vertex/face data (MuJoCo 2.2 <mesh vertex face>),
// attached to the target body as a visual-only geom; the body's primitive
// geoms move to a hidden geom group.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "ui/config.h"

namespace s2c::ui {

// Geom group the replaced primitives move to; the renderer hides it.
inline constexpr int kHiddenGroup = 5;

struct MeshData {
  std::vector<float> vertices;  // x y z per vertex, after scale and rotation
  std::vector<int> faces;       // three vertex indices per triangle
  std::array<float, 4> rgba{0.8f, 0.8f, 0.8f, 1.f};
  bool has_material_color = false;
  int vertex_count() const { return int(vertices.size() / 3); }
  int face_count() const { return int(faces.size() / 3); }
};

// Loads every mesh of the file (node transforms applied) into one triangle
// mesh, then applies spec.scale and spec.rotation. InputError naming the file
// when it is missing, assimp cannot read it, or it holds no triangles.
MeshData load_mesh(const SkinSpec& spec);

// The MJCF body a skin attaches to ("" for the world body): robot and human
// are resolved with `robot_player`, the player index of the robot.
std::string skin_body(const SkinSpec& spec, int robot_player);

// Returns `world_xml` with every skin added (meshes in <asset>, a geom per
// skin in its body, replaced primitives moved to kHiddenGroup). InputError
// naming the skin file for an unknown target body or a bad vector size.
std::string apply_skins(const std::string& world_xml, const std::vector<SkinSpec>& skins,
                        int robot_player);

}  // namespace s2c::ui
