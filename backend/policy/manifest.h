// The deploy folder's manifest (docs/CONSOLE.md, "Deploy folder"): which
// task policies a deploy folder holds, for which robot, opponent and game,
// and which of them run behind the folder's filter.
//
//   DEPLOY/manifest.json   {"format": "s2c-deploy-v1", "robot": "go2",
//                           "opponent": "human", "variant": "asymmetric",
//                           "methods": [{"name": "s2c", "file": "policies/s2c.ckpt",
//                                        "filtered": true}, ...]}
//
// Written by the experiment (training/experiment), read by the console
// (backend/console/methods.h) and `s2c deploy`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace s2c::policy {

inline constexpr const char* kDeployFormat = "s2c-deploy-v1";
// Bounds read_manifest enforces before looking at any field: the file's size,
// the JSON nesting depth (checked while parsing) and the number of methods.
inline constexpr size_t kMaxManifestBytes = 1 << 20;
inline constexpr int kMaxManifestDepth = 8;
inline constexpr size_t kMaxManifestMethods = 256;

struct ManifestMethod {
  std::string name;   // what the operator arms ([A-Za-z0-9_.+-], 1..64 characters)
  std::string file;   // checkpoint, relative to the deploy folder
  bool filtered = false;
};

struct DeployManifest {
  std::string format = kDeployFormat;
  std::string robot;     // robot model the policies were trained for
  std::string opponent;  // opponent model (the human's)
  std::string variant;   // game variant
  std::vector<ManifestMethod> methods;
};

// DIR/manifest.json. InputError naming the file and the field for anything
// missing or malformed (unknown keys, a bad name, a duplicate, a file outside
// the folder, a file over kMaxManifestBytes, nesting deeper than
// kMaxManifestDepth, more than kMaxManifestMethods methods). Values quoted in
// messages are escaped and cut to a short excerpt (base/text.h printable).
DeployManifest read_manifest(const std::string& dir);
// Writes DIR/manifest.json atomically (validated first).
void write_manifest(const std::string& dir, const DeployManifest& m);
// True for a valid method name.
bool valid_method_name(const std::string& name);

}  // namespace s2c::policy
