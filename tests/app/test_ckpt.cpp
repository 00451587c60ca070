// `s2c ckpt inspect` and `s2c ckpt export --format npz`: what inspect shows,
// that numpy reads every entry back exactly, that a policy's forward pass
// computed with numpy from the .npz (tests/app/test_ckpt_forward.py) matches
// s2c's within 1e-5, and one-line errors with exit code 2 for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "backend/base/rng.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"
#include "tests/app/cli.h"

namespace fs = std::filesystem;
using s2c::test::lines;
using s2c::test::run;

namespace {

std::string tmp(const std::string& name) {
  auto d = fs::temp_directory_path() / "s2c_ckpt_tests";
  fs::create_directories(d);
  return (d / name).string();
}

// A policy with mixed activations and a non-trivial normalizer.
s2c::policy::TaskPolicy make_policy() {
  using namespace s2c::nn;
  MlpSpec spec;
  spec.inputs = 7;
  spec.hidden = {16, 12, 8};
  spec.outputs = 3;
  spec.hidden_activations = {Activation::elu, Activation::tanh, Activation::relu};
  spec.output_activation = Activation::identity;
  Mlp actor(spec);
  s2c::Rng rng(11);
  actor.init_orthogonal(rng, 1.4142135623730951, 0.5);
  for (int l = 0; l < actor.layers(); ++l)
    for (Eigen::Index i = 0; i < actor.bias(l).size(); ++i) actor.bias(l)[i] = float(0.1 * rng.normal());
  RunningNormalizer norm(7, 5.0, 1e-8);
  Eigen::VectorXd mean(7), var(7);
  for (int i = 0; i < 7; ++i) {
    mean[i] = rng.uniform(-2, 2);
    var[i] = rng.uniform(0.2, 4.0);
  }
  norm.set_state(1000, mean, var);
  s2c::policy::PolicyMeta m;
  m.method = "s2c";
  m.robot = "planar";
  m.variant = "asymmetric";
  m.obs_dim = 7;
  m.act_dim = 3;
  m.iteration = 42;
  Eigen::VectorXf log_std = Eigen::VectorXf::Constant(3, -0.5f);
  return s2c::policy::TaskPolicy(m, std::move(actor), log_std, norm);
}

// -I: isolated (no script folder, user site or PYTHON* variables on the path).
std::string python() { return std::string(S2C_PYTHON) + " -I"; }

}  // namespace

TEST(Ckpt, ExportedPolicyForwardPassInNumpyMatchesS2c) {
  const auto pol = make_policy();
  s2c::nn::Checkpoint ck;
  pol.save(ck, "seat0");
  const std::string file = tmp("policy.ckpt"), npz = tmp("policy.npz"), obs_csv = tmp("obs.csv");
  ck.save(file);

  // Observations around the normalizer's mean, some far enough out to clip.
  s2c::Rng rng(5);
  const int n = 64;
  Eigen::MatrixXf obs(7, n);
  for (int b = 0; b < n; ++b)
    for (int i = 0; i < 7; ++i) obs(i, b) = float(pol.normalizer().mean()[i] + rng.uniform(-3, 3) * (b % 8 == 0 ? 8 : 1));
  std::ostringstream csv;
  csv.precision(9);
  for (int b = 0; b < n; ++b)
    for (int i = 0; i < 7; ++i) csv << obs(i, b) << (i + 1 < 7 ? "," : "\n");
  s2c::write_file_atomic(obs_csv, csv.str());
  Eigen::MatrixXf act;
  s2c::nn::Mlp::Workspace ws;
  pol.act(obs, true, nullptr, act, ws);

  auto r = run("ckpt export " + file + " --format npz --out " + npz);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("wrote " + npz), std::string::npos) << r.out;

  const std::string cmd = python() + " " + std::string(S2C_SOURCE_DIR) + "/tests/app/test_ckpt_forward.py " + npz +
                          " seat0 " + obs_csv + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  size_t k;
  while ((k = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, k);
  ASSERT_EQ(pclose(p), 0) << out;
  EXPECT_NE(out.find("method=s2c"), std::string::npos) << "text entries read back as str: " << out;
  std::vector<std::vector<std::string>> rows;
  for (const auto& row : s2c::csv_parse(out))
    if (row.size() == 3) rows.push_back(row);
  ASSERT_EQ(int(rows.size()), n) << out;
  double worst = 0;
  int clipped = 0, inside = 0;
  for (int b = 0; b < n; ++b)
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, std::fabs(std::stod(rows[size_t(b)][size_t(i)]) - double(act(i, b))));
      (std::fabs(act(i, b)) == 1.f ? clipped : inside) += 1;
    }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(inside, n) << "most actions inside (-1, 1), so the comparison is not only of clip bounds";
}

TEST(Ckpt, NumpyReadsEveryEntryTypeBack) {
  s2c::nn::Checkpoint ck;
  const std::vector<double> d = {1.5, -2.25e-300, 3};
  const std::vector<int64_t> i = {-7, int64_t(1) << 62};
  const std::vector<uint64_t> u = {~uint64_t(0), 0, 5, 6};
  const std::vector<float> m = {1, 2, 3, 4, 5, 6};
  ck.put_f64("a/f64", d);
  ck.put_i64("a/i64", i);
  ck.put_u64("a/u64", u, {2, 2});
  ck.put_f32("a/mat", m, {2, 3});
  ck.put_text("t/plain", "hello, world");
  ck.put_text("t/empty", "");
  ck.put_text("t/binary", std::string("\x00\x01\xff\n", 4));
  const std::string file = tmp("types.ckpt"), npz = tmp("types.npz");
  ck.save(file);
  auto r = run("ckpt export " + file + " --out " + npz);  // npz is the default format
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string script =
      "import numpy as np, sys\n"
      "z = np.load(sys.argv[1])\n"
      "assert sorted(z.files) == ['a/f64','a/i64','a/mat','a/u64','t/binary','t/empty','t/plain'], z.files\n"
      "assert z['a/f64'].dtype == np.float64 and z['a/f64'].tolist() == [1.5, -2.25e-300, 3.0]\n"
      "assert z['a/i64'].dtype == np.int64 and z['a/i64'].tolist() == [-7, 1 << 62]\n"
      "assert z['a/u64'].dtype == np.uint64 and z['a/u64'].tolist() == [[2**64 - 1, 0], [5, 6]]\n"
      "assert z['a/mat'].dtype == np.float32 and z['a/mat'].tolist() == [[1, 2, 3], [4, 5, 6]]\n"
      "assert str(z['t/plain']) == 'hello, world' and str(z['t/empty']) == ''\n"
      "assert z['t/binary'].dtype == np.uint8 and z['t/binary'].tolist() == [0, 1, 255, 10]\n"
      "print('ok')\n";
  const std::string py = tmp("check_npz_types.py");
  s2c::write_file_atomic(py, script);
  FILE* p = popen((python() + " " + py + " " + npz + " 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  size_t k;
  while ((k = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, k);
  EXPECT_EQ(pclose(p), 0) << out;
  EXPECT_EQ(out, "ok\n");
  // Equal checkpoints give equal archives (fixed time stamps, sorted names).
  const std::string again = tmp("types2.npz");
  ASSERT_EQ(run("ckpt export " + file + " --out " + again).code, 0);
  EXPECT_EQ(s2c::read_file(npz), s2c::read_file(again));
}

TEST(Ckpt, InspectShowsLayersSizesNormalizerMetadataAndChecksum) {
  const auto pol = make_policy();
  s2c::nn::Checkpoint ck;
  pol.save(ck, "seat0");
  ck.put_text("trainer/config_hash", "abc123");
  const std::string file = tmp("inspect.ckpt");
  ck.save(file);
  auto r = run("ckpt inspect " + file);
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* want :
       {"seat0: method s2c, robot planar, variant asymmetric, layout policy-obs-v1, player 0, obs 7, actions 3, "
        "iteration 42",
        "seat0/actor: 7-16-12-8-3 elu,tanh,relu,identity",
        "layer 0: 7 -> 16, elu", "layer 2: 12 -> 8, relu", "layer 3: 8 -> 3, identity",
        "seat0/obs_norm: dim 7, count 1000, clip 5, eps 1e-08", "trainer/config_hash = 'abc123'",
        "seat0/log_std = [-0.5, -0.5, -0.5]", "seat0/actor/params"})
    EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  // The checksum is the file's SHA-256 trailer.
  const std::string bytes = s2c::read_file(file);
  std::string hex;
  for (unsigned char c : bytes.substr(bytes.size() - 32)) {
    char h[3];
    std::snprintf(h, sizeof h, "%02x", c);
    hex += h;
  }
  EXPECT_NE(r.out.find("checksum: sha256 " + hex + " (verified)"), std::string::npos) << r.out;
  const int params = 7 * 16 + 16 + 16 * 12 + 12 + 12 * 8 + 8 + 8 * 3 + 3;
  EXPECT_NE(r.out.find(std::to_string(params) + " parameters"), std::string::npos) << r.out;
}

TEST(Ckpt, BadInputIsOneLineNamingFileAndFieldExitTwo) {
  s2c::nn::Checkpoint ck;
  make_policy().save(ck, "seat0");
  const std::string good = tmp("good.ckpt");
  ck.save(good);

  auto r = run("ckpt inspect " + tmp("missing.ckpt"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("missing.ckpt"), std::string::npos) << r.out;

  // A flipped payload byte: the checksum names it.
  std::string bytes = s2c::read_file(good);
  bytes[bytes.size() / 2] ^= 0x40;
  const std::string corrupt = tmp("corrupt.ckpt");
  s2c::write_file_atomic(corrupt, bytes);
  for (const std::string& cmd : {"ckpt inspect " + corrupt, "ckpt export " + corrupt + " --out " + tmp("c.npz")}) {
    r = run(cmd);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("corrupt.ckpt"), std::string::npos) << r.out;
  }

  // A parameter that is not finite: the entry and the index are named, and
  // an existing output is left as it was.
  s2c::nn::Checkpoint nan_ck = ck;
  auto params = nan_ck.f32("seat0/actor/params");
  params[3] = std::nanf("");
  nan_ck.put_f32("seat0/actor/params", params);
  const std::string nanfile = tmp("nan.ckpt"), out = tmp("kept.npz");
  nan_ck.save(nanfile);
  s2c::write_file_atomic(out, "previous contents");
  r = run("ckpt export " + nanfile + " --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("nan.ckpt"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seat0/actor/params"), std::string::npos) << r.out;
  EXPECT_EQ(s2c::read_file(out), "previous contents");

  // Not a checkpoint; an unknown format; a missing --out.
  const std::string text = tmp("text.ckpt");
  s2c::write_file_atomic(text, "hello\n");
  r = run("ckpt inspect " + text);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("text.ckpt: not an s2c checkpoint"), std::string::npos) << r.out;
  r = run("ckpt export " + good + " --format hdf5 --out " + tmp("x.h5"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("--format"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp("x.h5")));
  r = run("ckpt export " + good);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
}
