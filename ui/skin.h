// Visual skins: a mesh file in any format assimp reads (OBJ, DAE, glTF, FBX,
// STL, PLY...) replaces the primitive visuals of the robot, the human or the
// venue. The mesh is loaded with assimp, scaled and rotated, and written into
// the world's MJCF as inline vertex/face data (MuJoCo 2.2 <mesh vertex face>),
// attached to the target body as a visual-only geom; the body's primitive
// geoms move to a hidden geom group. Tags: textured fiducials on thin boxes
// (SceneTag), for the overhead-camera tracker's rendered test frames.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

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

// A fiducial drawn in the scene (for the overhead-camera tracker's tests and
// benchmark; hardware/tracker makes the images): a thin box whose top face
// shows `gray` as a MuJoCo texture, image row 0 along the face's +y edge and
// column 0 along its -x edge. Visual only (no contact, no mass).
struct SceneTag {
  std::string target = "venue";         // robot | human (their trunk body) | venue (the world)
  std::array<double, 3> pos{0, 0, 0};   // centre of the top face in the target's frame (m)
  double yaw = 0;                       // the face's x axis from the frame's x axis (rad)
  double size = 0.2;                    // edge of the square face (m)
  int side = 0;                         // image side (px)
  std::vector<unsigned char> gray;      // side x side, 8-bit, row-major
};

// Returns `world_xml` with a textured thin box per tag (a flat placeholder
// texture of the image's size, a material and a geom, named ui_tag_K).
// InputError for a target the world has no body for.
std::string apply_tags(const std::string& world_xml, const std::vector<SceneTag>& tags,
                       int robot_player);
// Writes the tag images into the placeholder textures of a model compiled
// from apply_tags' MJCF (before the GL context uploads them).
void fill_tag_textures(mjModel* m, const std::vector<SceneTag>& tags);

}  // namespace s2c::ui
