// Checkpoint files: bit-exact round trips, exact resume, and every kind of
// corrupt input rejected with an InputError naming the file (and the entry).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/hash.h"
#include "backend/nn/checkpoint.h"
#include "backend/nn/nn.h"  // the umbrella header
#include "tests/nn/fd.h"

namespace s2c::nn {
namespace {

using test::random_matrix;

std::string temp_dir() {
  const auto d = std::filesystem::temp_directory_path() /
                 ("s2c_nn_ckpt_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(d);
  return d.string();
}

Checkpoint sample_checkpoint() {
  Checkpoint ck;
  const float f[6] = {1.5f, -0.0f, std::numeric_limits<float>::denorm_min(), 3e38f,
                      std::numeric_limits<float>::infinity(), 7.0f};
  ck.put_f32("a/f32", f, {2, 3});
  const double d[2] = {M_PI, -1e-300};
  ck.put_f64("a/f64", d);
  const int64_t i[3] = {-1, 0, std::numeric_limits<int64_t>::max()};
  ck.put_i64("b/i64", i);
  const uint64_t u[1] = {0xFFFFFFFFFFFFFFFFull};
  ck.put_u64("b/u64", u);
  ck.put_text("c/meta", "{\"algo\": \"ppo\", \"iteration\": 12}");
  ck.put_f32("d/empty", std::span<const float>());
  return ck;
}

// Re-seals bytes with a valid checksum (to reach the parser's structural checks).
std::string reseal(std::string bytes) {
  bytes.resize(bytes.size() - 32);
  return bytes + sha256_raw(bytes);
}

void expect_input_error(std::string_view bytes, const std::string& must_contain, const std::string& note) {
  try {
    Checkpoint::parse(bytes, "run/policy.ckpt");
    ADD_FAILURE() << "no error for " << note;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("run/policy.ckpt"), std::string::npos) << msg;
    EXPECT_NE(msg.find(must_contain), std::string::npos) << note << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "multi-line message: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << note << ": wrong exception type: " << e.what();
  }
}

TEST(Checkpoint, RoundTripIsBitExact) {
  const Checkpoint ck = sample_checkpoint();
  const std::string bytes = ck.serialize();
  const Checkpoint back = Checkpoint::parse(bytes, "mem");
  EXPECT_EQ(back.serialize(), bytes);
  EXPECT_EQ(back.names(), ck.names());
  EXPECT_EQ(back.shape("a/f32"), (Checkpoint::Shape{2, 3}));
  EXPECT_EQ(back.type("b/u64"), Checkpoint::Type::u64);
  const auto f = back.f32("a/f32");
  const auto f0 = ck.f32("a/f32");
  EXPECT_EQ(std::memcmp(f.data(), f0.data(), f.size() * 4), 0);  // −0 and denormals intact
  EXPECT_TRUE(std::signbit(f[1]));
  EXPECT_EQ(back.f64("a/f64")[0], M_PI);
  EXPECT_EQ(back.i64("b/i64")[2], std::numeric_limits<int64_t>::max());
  EXPECT_EQ(back.u64("b/u64")[0], 0xFFFFFFFFFFFFFFFFull);
  EXPECT_EQ(back.text("c/meta"), "{\"algo\": \"ppo\", \"iteration\": 12}");
  EXPECT_TRUE(back.f32("d/empty").empty());
  // Files: atomic save, load, same bytes.
  const std::string path = temp_dir() + "/x.ckpt";
  ck.save(path);
  EXPECT_EQ(read_file(path), bytes);
  EXPECT_EQ(Checkpoint::load(path).serialize(), bytes);
  EXPECT_EQ(Checkpoint::load(path).source(), path);
}

TEST(Checkpoint, WrongTypeMissingEntryAndWrongShapeAreInputErrors) {
  const Checkpoint ck = Checkpoint::parse(sample_checkpoint().serialize(), "run/policy.ckpt");
  EXPECT_THROW(ck.f64("a/f32"), InputError);
  EXPECT_THROW(ck.text("nope"), InputError);
  float out[6];
  EXPECT_THROW(ck.read_f32("a/f32", out, {3, 2}), InputError);
  EXPECT_NO_THROW(ck.read_f32("a/f32", out, {2, 3}));
  try {
    ck.read_f32("a/f32", out, {6});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a/f32"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[2,3]"), std::string::npos);
  }
  Checkpoint w;
  EXPECT_THROW(w.put_f32("bad\nname", std::span<const float>()), std::invalid_argument);
  const float two[2] = {1, 2};
  EXPECT_THROW(w.put_f32("x", two, {3}), std::invalid_argument);
}

TEST(Checkpoint, EveryFlippedByteIsDetected) {
  const std::string good = sample_checkpoint().serialize();
  for (size_t i = 0; i < good.size(); ++i) {
    for (unsigned char mask : {0x01, 0x80}) {
      std::string bad = good;
      bad[i] = char(bad[i] ^ mask);
      EXPECT_THROW(Checkpoint::parse(bad, "f"), InputError) << "byte " << i << " mask " << int(mask);
    }
  }
}

TEST(Checkpoint, EveryTruncationAndExtensionIsDetected) {
  const std::string good = sample_checkpoint().serialize();
  for (size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW(Checkpoint::parse(std::string_view(good).substr(0, n), "f"), InputError) << "length " << n;
  EXPECT_THROW(Checkpoint::parse(good + "x", "f"), InputError);
  // Truncated but resealed: the structural checks catch it, naming an entry.
  expect_input_error(reseal(good.substr(0, good.size() - 40)), "entry", "resealed truncation");
}

TEST(Checkpoint, HeaderErrorsNameTheProblem) {
  const std::string good = sample_checkpoint().serialize();
  std::string magic = good;
  magic[0] = 'X';
  expect_input_error(magic, "not an s2c checkpoint", "wrong magic");
  expect_input_error("", "not an s2c checkpoint", "empty file");
  expect_input_error("hello world, this is not a checkpoint at all......", "not an s2c checkpoint", "text file");
  std::string version = good;
  version[8] = 2;
  expect_input_error(reseal(version), "version 2", "wrong version");
  std::string count = good;
  const uint64_t huge = 0x7FFFFFFFFFFFFFFFull;
  std::memcpy(&count[16], &huge, 8);
  expect_input_error(reseal(count), "entry count", "huge entry count");
}

// Offset of the first entry's fields in sample_checkpoint(): names sorted, so
// entry 0 is "a/f32" (2 dims).
constexpr size_t kName0 = 24 + 4;
constexpr size_t kType0 = kName0 + 5;
constexpr size_t kDims0 = kType0 + 4;
constexpr size_t kPayload0 = kDims0 + 16;

TEST(Checkpoint, AdversarialLengthsAreBoundsChecked) {
  const std::string good = sample_checkpoint().serialize();
  auto with_u64 = [&](size_t at, uint64_t v) {
    std::string b = good;
    std::memcpy(&b[at], &v, 8);
    return reseal(b);
  };
  auto with_u32 = [&](size_t at, uint32_t v) {
    std::string b = good;
    std::memcpy(&b[at], &v, 4);
    return reseal(b);
  };
  expect_input_error(with_u32(24, 0xFFFFFFFFu), "name length", "huge name length");
  expect_input_error(with_u32(24, 0), "name length", "zero name length");
  expect_input_error(with_u64(kPayload0, 0xFFFFFFFFFFFFFFF0ull), "a/f32", "huge payload length");
  expect_input_error(with_u64(kPayload0, 20), "a/f32", "payload not matching shape");
  expect_input_error(with_u64(kDims0, 0x4000000000000000ull), "a/f32", "overflowing dims");
  expect_input_error(with_u64(kDims0, 1ull << 40), "a/f32", "dims not matching payload");
  {
    // Consistent shape and payload length, both far beyond the file.
    std::string b = good;
    const uint64_t dim = 1ull << 40, payload = (1ull << 40) * 3 * 4;
    std::memcpy(&b[kDims0], &dim, 8);
    std::memcpy(&b[kPayload0], &payload, 8);
    expect_input_error(reseal(b), "exceeds", "payload beyond the file");
  }
  std::string type = good;
  type[kType0] = 9;
  expect_input_error(reseal(type), "unknown type code 9", "bad type");
  std::string ndim = good;
  ndim[kType0 + 1] = 200;
  expect_input_error(reseal(ndim), "dimensions", "too many dims");
  std::string name = good;
  name[kName0] = '\n';
  expect_input_error(reseal(name), "not printable", "control character in name");
}

TEST(Checkpoint, RandomGarbageNeverCrashes) {
  // Valid header and checksum around random entry bytes: parse must either
  // succeed or throw InputError (run under the sanitizer build too).
  Rng rng(99);
  const std::string good = sample_checkpoint().serialize();
  int errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string b = good.substr(0, good.size() - 32);
    const int flips = 1 + int(rng.below(8));
    for (int k = 0; k < flips; ++k) b[size_t(16 + rng.below(b.size() - 16))] = char(rng.next());
    b.resize(size_t(24 + rng.below(b.size() - 23)));
    b += sha256_raw(b);
    try {
      Checkpoint::parse(b, "f");
    } catch (const InputError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 2900);
}

TEST(Checkpoint, MissingFileIsInputError) {
  EXPECT_THROW(Checkpoint::load(temp_dir() + "/does_not_exist.ckpt"), InputError);
}

// ---------------------------------------------------------------- helpers

TEST(CheckpointHelpers, FullTrainingStateResumesExactly) {
  const std::string path = temp_dir() + "/state.ckpt";
  Mlp net(MlpSpec::make(6, {16, 8}, 2, Activation::elu, Activation::tanh));
  Rng rng(1);
  net.init_orthogonal(rng);
  Adam opt(net.num_params(), AdamConfig{1e-3, 0.9, 0.999, 1e-5});
  RunningNormalizer norm(6);
  Rng data_rng(2);
  auto train_step = [&](Mlp& n, Adam& o, RunningNormalizer& nm, Rng& r) {
    Eigen::MatrixXf x(6, 32);
    for (Eigen::Index j = 0; j < x.size(); ++j) x.data()[j] = float(r.normal());
    nm.update(x);
    nm.normalize(x);
    Mlp::Workspace ws;
    const Eigen::MatrixXf y = n.forward(x, ws);
    n.zero_grad();
    n.backward(ws, y);  // L = ½‖y‖²
    o.step(n.params(), n.grads());
  };
  for (int i = 0; i < 3; ++i) train_step(net, opt, norm, data_rng);

  Checkpoint ck;
  save_mlp(ck, "policy", net);
  save_adam(ck, "policy/adam", opt);
  save_normalizer(ck, "obs_norm", norm);
  save_rng(ck, "rng/data", data_rng);
  ck.put_text("meta", "{\"iteration\": 3}");
  ck.save(path);

  const Checkpoint in = Checkpoint::load(path);
  Mlp net2 = make_mlp(in, "policy");
  EXPECT_EQ(net2.spec(), net.spec());
  EXPECT_EQ(net2.params(), net.params());
  Adam opt2(net2.num_params());
  load_adam(in, "policy/adam", opt2, true);
  EXPECT_EQ(opt2.config().eps, 1e-5);
  RunningNormalizer norm2(6);
  load_normalizer(in, "obs_norm", norm2);
  Rng rng2(12345);
  load_rng(in, "rng/data", rng2);
  EXPECT_EQ(rng2.state(), data_rng.state());

  for (int i = 0; i < 3; ++i) {
    train_step(net, opt, norm, data_rng);
    train_step(net2, opt2, norm2, rng2);
  }
  EXPECT_EQ(net.params(), net2.params());
  EXPECT_EQ(opt.m(), opt2.m());
  EXPECT_EQ(norm.mean(), norm2.mean());
  EXPECT_EQ(data_rng.next(), rng2.next());
}

// Issue 12 item 8: sizes are bounded and tied to the parameters actually in
// the file before anything is allocated; non-finite weights are refused.
Checkpoint claimed_network(std::vector<int64_t> sizes, std::span<const float> params) {
  Checkpoint ck;
  ck.put_i64("p/sizes", sizes);
  std::string acts;
  for (size_t i = 0; i + 1 < sizes.size(); ++i) acts += i ? ",elu" : "elu";
  if (sizes.size() >= 2) acts = acts.substr(0, acts.size() - 3) + "identity";
  ck.put_text("p/activations", acts);
  ck.put_f32("p/params", params);
  return Checkpoint::parse(ck.serialize(), "run/policy.ckpt");
}

void expect_entry_error(const std::function<void()>& fn, const std::string& entry, const std::string& note) {
  try {
    fn();
    ADD_FAILURE() << "no error for " << note;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run/policy.ckpt"), std::string::npos) << m;
    EXPECT_NE(m.find(entry), std::string::npos) << note << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  } catch (const std::exception& e) {
    ADD_FAILURE() << note << ": " << e.what() << " instead of an InputError";  // was bad_alloc
  }
}

TEST(CheckpointHelpers, HugeWidthsAreRefusedBeforeAllocating) {
  // Two 2^24-wide layers were accepted (2.8e14 parameters: bad_alloc, exit 1).
  const float none[1] = {0};
  expect_entry_error([&] { make_mlp(claimed_network({4, 1 << 24, 1 << 24, 2}, {none, 0}), "p"); },
                     "p/sizes", "16M-wide layers");
  expect_entry_error([&] { make_mlp(claimed_network({4, kMaxMlpWidth + 1, 2}, {none, 0}), "p"); },
                     "p/sizes", "one past the width bound");
  // Within the width bound but over the parameter bound.
  expect_entry_error(
      [&] { make_mlp(claimed_network({kMaxMlpWidth, kMaxMlpWidth, kMaxMlpWidth, 2}, {none, 0}), "p"); },
      "p/sizes", "over the parameter bound");
  // Too deep.
  expect_entry_error([&] { make_mlp(claimed_network(std::vector<int64_t>(kMaxMlpLayers + 2, 2), {none, 0}), "p"); },
                     "p/sizes", "too many layers");
}

TEST(CheckpointHelpers, ANetworkClaimingMoreParametersThanItCarriesIsRefused) {
  // 4-40000-2: 240002 parameters claimed, 10 carried. The old loader built
  // the network first (a 40k x 40k variant touched ~13 GB) and only then
  // compared sizes; now load_mlp_spec itself refuses, naming p/params.
  std::vector<float> ten(10, 0.5f);
  expect_entry_error([&] { load_mlp_spec(claimed_network({4, 40000, 2}, ten), "p"); }, "p/params",
                     "parameters missing from the file");
  // The right count passes.
  std::vector<float> exact(size_t(4 * 3 + 3 + 3 * 2 + 2), 0.25f);
  const MlpSpec s = load_mlp_spec(claimed_network({4, 3, 2}, exact), "p");
  EXPECT_EQ(s.sizes(), (std::vector<int>{4, 3, 2}));
  EXPECT_EQ(make_mlp(claimed_network({4, 3, 2}, exact), "p").params()[0], 0.25f);
  // Parameters of another type.
  Checkpoint wrong;
  const int64_t sz[2] = {1, 1};
  wrong.put_i64("p/sizes", sz);
  wrong.put_text("p/activations", "identity");
  const double two[2] = {1, 2};
  wrong.put_f64("p/params", two);
  expect_entry_error([&] { make_mlp(Checkpoint::parse(wrong.serialize(), "run/policy.ckpt"), "p"); }, "p/params",
                     "float64 parameters");
}

TEST(CheckpointHelpers, NonFiniteWeightsAreRefused) {
  const MlpSpec spec = MlpSpec::make(3, {4}, 2, Activation::elu);
  Mlp good(spec);
  Rng rng(3);
  good.init_orthogonal(rng);
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()}) {
    Mlp net = good;
    net.params()[7] = bad;
    Checkpoint ck;
    save_mlp(ck, "actor", net);
    const Checkpoint in = Checkpoint::parse(ck.serialize(), "run/policy.ckpt");
    expect_entry_error([&] { make_mlp(in, "actor"); }, "actor/params", "a non-finite weight");
    try {
      make_mlp(in, "actor");
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("parameter 7"), std::string::npos) << e.what();
    }
    // load_mlp into an existing network: refused, and the network is untouched.
    Mlp target = good;
    target.params().setConstant(0.5f);
    EXPECT_THROW(load_mlp(in, "actor", target), InputError);
    EXPECT_TRUE((target.params().array() == 0.5f).all());
  }
}

TEST(CheckpointHelpers, ShapeMismatchNamesFileAndEntry) {
  const std::string path = temp_dir() + "/policy.ckpt";
  Checkpoint ck;
  Mlp big(MlpSpec::make(62, {512, 256, 128}, 12, Activation::elu));
  save_mlp(ck, "policy", big);
  RunningNormalizer n62(62);
  save_normalizer(ck, "obs_norm", n62);
  Adam opt(big.num_params());
  save_adam(ck, "adam", opt);
  ck.save(path);
  const Checkpoint in = Checkpoint::load(path);

  auto expect_msg = [&](auto fn, const std::string& entry) {
    try {
      fn();
      ADD_FAILURE() << "no error for " << entry;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path), std::string::npos) << m;
      EXPECT_NE(m.find(entry), std::string::npos) << m;
    }
  };
  Mlp small(MlpSpec::make(62, {256}, 12, Activation::elu));
  expect_msg([&] { load_mlp(in, "policy", small); }, "policy/sizes");
  Mlp other_act(MlpSpec::make(62, {512, 256, 128}, 12, Activation::tanh));
  expect_msg([&] { load_mlp(in, "policy", other_act); }, "policy/activations");
  expect_msg([&] { load_mlp(in, "value", big); }, "value/sizes");
  RunningNormalizer n60(60);
  expect_msg([&] { load_normalizer(in, "obs_norm", n60); }, "obs_norm/mean");
  Adam small_opt(small.num_params());
  expect_msg([&] { load_adam(in, "adam", small_opt); }, "adam/m");
  Rng r;
  expect_msg([&] { load_rng(in, "obs_norm/mean", r); }, "obs_norm/mean");
  // A stored spec that is itself invalid.
  Checkpoint bad;
  const int64_t sizes[3] = {4, -1, 2};
  bad.put_i64("p/sizes", sizes);
  bad.put_text("p/activations", "relu,identity");
  bad.put_f32("p/params", std::span<const float>());
  EXPECT_THROW(make_mlp(Checkpoint::parse(bad.serialize(), path), "p"), InputError);
  Checkpoint bad_act;
  const int64_t ok_sizes[3] = {4, 3, 2};
  bad_act.put_i64("p/sizes", ok_sizes);
  bad_act.put_text("p/activations", "relu,swish");
  EXPECT_THROW(make_mlp(Checkpoint::parse(bad_act.serialize(), path), "p"), InputError);
}

}  // namespace
}  // namespace s2c::nn
