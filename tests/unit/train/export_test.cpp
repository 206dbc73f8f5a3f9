// The firmware's form of a policy: quantisation (boogie::train::quantise_policy), the int16
// inference of the core (core::PolicyNet), the blob (fw::encode/decode_policy_blob) and what the
// loader refuses.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include <gtest/gtest.h>

#include <zlib.h>

#include "boogie/core/policy_blob.hpp"
#include "boogie/core/policy_net.hpp"
#include "boogie/core/policy_runner.hpp"
#include "boogie/fw/policy_blob.hpp"
#include "boogie/train/export.hpp"

namespace boogie::train {
namespace {

/// A default-preset policy with random weights (hidden weights U(±1/√fan_in), outputs larger
/// than training starts with so that the tanh is not flat) and random observations.
Policy random_policy(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int obs = static_cast<int>(core::observation_size(core::ActionSpace::kTripod));
  return Policy{"default", env::ActionSpace::kTripod, Mlp({obs, 64, 64, 3}, Output::kTanh, rng, 0.3), "test"};
}

std::vector<std::vector<double>> random_observations(std::size_t n, std::size_t size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::vector<double>> v(n, std::vector<double>(size));
  for (auto& o : v) {
    for (double& x : o) x = u(rng);
  }
  return v;
}

void fix_crc(std::vector<std::uint8_t>& b) {
  const auto crc = static_cast<std::uint32_t>(::crc32(::crc32(0L, Z_NULL, 0), b.data(), static_cast<uInt>(b.size() - 4)));
  std::memcpy(b.data() + b.size() - 4, &crc, 4);
}

std::string decode_error(const std::vector<std::uint8_t>& b) {
  try {
    fw::decode_policy_blob(b, "p.bqn");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Export, TheInt16NetworkFollowsTheFloatOne) {
  const Policy p = random_policy(1);
  const auto calibration = random_observations(500, p.observation_size(), 2);
  const fw::QuantisedPolicy q = quantise_policy(p, calibration);
  EXPECT_EQ(q.check(), "");
  const auto obs = random_observations(2000, p.observation_size(), 3);
  const double err = max_action_error(p, q, obs);
  EXPECT_LT(err, 1e-2);
  EXPECT_GT(err, 0.0);  // it is quantised
  // The simulation of the same scheme agrees with the real kernel's order of magnitude, and
  // int8 is worse.
  const double sim16 = simulated_max_action_error(p, calibration, obs, 16, 16);
  const double sim8 = simulated_max_action_error(p, calibration, obs, 8, 8);
  EXPECT_LT(sim16, 1e-2);
  EXPECT_GT(sim8, 4 * sim16);
  std::printf("[figure] random 69-64-64-3 policy, 2000 observations: max |da| int16 %.2e (simulated %.2e), int8 simulated %.2e\n", err, sim16, sim8);
}

// The float variant of the same source: the trained network's weights as floats.
TEST(Export, TheFloatNetworkIsTheTrainedOne) {
  const Policy p = random_policy(11);
  const Mlp& m = p.actor;
  std::vector<std::vector<float>> weights(m.layers()), biases(m.layers());
  core::NetView<float> view;
  view.layers = static_cast<std::uint8_t>(m.layers());
  for (std::size_t l = 0; l < m.layers(); ++l) {
    const Matrix& w = m.weights()[l];
    const std::size_t stride = (static_cast<std::size_t>(w.cols()) + 7) / 8 * 8;
    weights[l].assign(static_cast<std::size_t>(w.rows()) * stride, 0.0f);
    for (Eigen::Index r = 0; r < w.rows(); ++r) {
      for (Eigen::Index c = 0; c < w.cols(); ++c) weights[l][static_cast<std::size_t>(r) * stride + static_cast<std::size_t>(c)] = static_cast<float>(w(r, c));
      biases[l].push_back(static_cast<float>(m.biases()[l](r)));
    }
    view.layer[l] = {static_cast<std::uint16_t>(w.rows()), static_cast<std::uint16_t>(w.cols()), static_cast<std::uint16_t>(stride), weights[l].data(),
                     biases[l].data(), nullptr, nullptr};
  }
  ASSERT_TRUE(view.fits());
  core::PolicyNet<float> net(view);
  double worst = 0.0;
  for (const auto& o : random_observations(500, p.observation_size(), 12)) {
    const std::vector<float> f(o.begin(), o.end());
    const auto& a = net.infer(f.data());
    const std::vector<double> ref = p.act(o);
    for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] - static_cast<double>(a[i])));
  }
  EXPECT_LT(worst, 1e-5);  // float rounding only
}

TEST(Export, SplitAcrossTicksGivesTheSameActionBitForBit) {
  const Policy p = random_policy(4);
  const fw::QuantisedPolicy q = quantise_policy(p, random_observations(200, p.observation_size(), 5));
  const auto obs = random_observations(20, p.observation_size(), 6);
  core::PolicyNet<std::int16_t> whole(q.view());
  core::PolicyNet<std::int16_t> split(q.view());
  for (const auto& o : obs) {
    const std::vector<float> f(o.begin(), o.end());
    const auto a = whole.infer(f.data());
    split.begin(f.data());
    int calls = 1;
    while (!split.run(5)) ++calls;
    EXPECT_GE(calls, static_cast<int>(q.view().rows_total() / 8));  // 5 rows asked: two blocks of four at most
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(a[i], split.output()[i]);
  }
}

/// The int16 inference written out plainly, row by row from q15_weight_index: the kernel's
/// blocks of rows, its padding and its order of additions must not change a bit.
std::vector<float> reference_int16(const fw::QuantisedPolicy& q, const std::vector<float>& obs) {
  std::vector<std::int16_t> x;
  for (float v : obs) x.push_back(core::to_q15(v));
  std::vector<float> out;
  for (std::size_t l = 0; l < q.layers.size(); ++l) {
    const fw::QuantisedLayer& L = q.layers[l];
    std::vector<std::int16_t> y;
    for (std::size_t r = 0; r < L.rows; ++r) {
      std::int64_t acc = L.bias[r];
      for (std::size_t c = 0; c < L.cols; ++c) acc += std::int64_t{L.weights[core::q15_weight_index(L.stride, r, c)]} * x[c];
      if (l + 1 == q.layers.size()) {
        out.push_back(core::tanh(static_cast<float>(acc) * L.out_scale[r]));
      } else {
        y.push_back(core::detail::requantise_relu(static_cast<std::int32_t>(acc), L.shift[r]));
      }
    }
    x = y;
  }
  return out;
}

// Layers whose rows are not a multiple of the kernel's block of 4 (nor their strides of 8), and
// observations at and beyond the Q15 range's ends and NaN: the kernel gives the plain sums.
TEST(Export, TheBlockedKernelGivesThePlainInferenceBitForBit) {
  std::mt19937_64 rng(21);
  const int obs_size = static_cast<int>(core::observation_size(core::ActionSpace::kTripod));
  const Policy p{"default", env::ActionSpace::kTripod, Mlp({obs_size, 10, 7, 3}, Output::kTanh, rng, 0.3), "test"};
  const fw::QuantisedPolicy q = quantise_policy(p, random_observations(200, p.observation_size(), 22));
  ASSERT_EQ(q.check(), "");
  EXPECT_EQ(q.layers[1].stride, 16);
  EXPECT_EQ(q.layers[1].weights.size(), 8U * 16U);  // 7 rows: one padding row
  core::PolicyNet<std::int16_t> net(q.view());
  auto obs = random_observations(200, p.observation_size(), 23);
  const float ends[] = {1.0f, -1.0f, 0.99997f, -0.99997f, 1.5f, -1.5f, 1e30f, -1e30f, 1e-40f, std::nanf(""), -0.0f, 3.0517578e-5f};
  for (std::size_t i = 0; i < std::size(ends); ++i) obs[i % obs.size()][i] = ends[i];
  for (const auto& o : obs) {
    const std::vector<float> f(o.begin(), o.end());
    const auto& a = net.infer(f.data());
    const std::vector<float> ref = reference_int16(q, f);
    for (std::size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(a[i], ref[i]);
  }
}

// The runner: one inference per period, the action applied once its last row is done, and
// its CPG input is the environment's mapping of the smoothed action.
TEST(Export, TheRunnerActsOncePerPeriodAfterItsRows) {
  const Policy p = random_policy(7);
  const fw::QuantisedPolicy q = quantise_policy(p, random_observations(200, p.observation_size(), 8));
  core::PolicyRunner<std::int16_t, double> runner(q.view(), q.mapping);
  const core::ActionMap<double> map = core::ActionMap<double>::from(q.mapping);
  const double zero[3] = {0, 0, 0};
  const core::CpgInput<double> nominal = map.to_cpg_input(zero);
  core::JointSensors<double> joints{};
  core::BodySensors<double> body{};
  joints.q_rad[0] = 0.2;
  const std::size_t ticks_to_act = (q.view().rows_total() + core::kPolicyRowsPerTick - 1) / core::kPolicyRowsPerTick;
  for (std::uint32_t t = 0; t < 2 * q.mapping.period_ticks; ++t) {
    const core::CpgInput<double> in = runner.tick(t, joints, body);
    if (t + 1 < ticks_to_act) {
      EXPECT_EQ(in.mu, nominal.mu) << t;
    } else if (t + 1 == ticks_to_act) {
      EXPECT_NE(in.mu, nominal.mu) << t;
    }
  }
  EXPECT_EQ(runner.inferences(), 2U);
  // After the first action the smoothed action is k·a.
  core::PolicyRunner<std::int16_t, double> one(q.view(), q.mapping);
  for (std::uint32_t t = 0; t < ticks_to_act; ++t) one.tick(t, joints, body);
  double smoothed[3];
  for (std::size_t i = 0; i < 3; ++i) smoothed[i] = q.mapping.smoothing * one.action()[i];
  EXPECT_EQ(one.input().mu, map.to_cpg_input(smoothed).mu);
  EXPECT_EQ(one.input().theta_hk_rad, map.to_cpg_input(smoothed).theta_hk_rad);
}

TEST(Export, TheBlobRoundTripsAndTheLoaderRefusesWhatIsWrong) {
  const Policy p = random_policy(9);
  const fw::QuantisedPolicy q = quantise_policy(p, random_observations(200, p.observation_size(), 10));
  const std::vector<std::uint8_t> blob = fw::encode_policy_blob(q);
  const fw::QuantisedPolicy back = fw::decode_policy_blob(blob, "p.bqn");
  EXPECT_EQ(fw::encode_policy_blob(back), blob);
  ASSERT_EQ(back.layers.size(), 3U);
  EXPECT_EQ(back.layers[0].weights, q.layers[0].weights);
  EXPECT_EQ(back.layers[2].out_scale, q.layers[2].out_scale);
  EXPECT_EQ(back.mapping.period_ticks, 50);

  std::vector<std::uint8_t> b = blob;
  b[0] = 'X';
  EXPECT_NE(decode_error(b).find("not an exported policy"), std::string::npos);
  b = blob;
  b[8] = 1;  // version 1: the weights row by row
  fix_crc(b);
  EXPECT_NE(decode_error(b).find("version 1, this firmware reads version 2"), std::string::npos) << decode_error(b);
  b = blob;
  b[b.size() / 2] ^= 0x10;
  EXPECT_NE(decode_error(b).find("CRC-32 mismatch"), std::string::npos);
  b.assign(blob.begin(), blob.begin() + static_cast<std::ptrdiff_t>(blob.size() / 2));
  EXPECT_NE(decode_error(b).find("p.bqn: CRC-32 mismatch (corrupt or truncated)"), std::string::npos) << decode_error(b);
  b = blob;
  b.insert(b.end() - 4, {0, 0, 0, 0});  // a longer file than its sizes say
  fix_crc(b);
  EXPECT_NE(decode_error(b).find("its layer sizes say"), std::string::npos) << decode_error(b);
  // A network the firmware would overflow on: every weight of a row at full scale.
  fw::QuantisedPolicy big = q;
  for (std::size_t c = 0; c < big.layers[0].cols; ++c) big.layers[0].weights[core::q15_weight_index(big.layers[0].stride, 0, c)] = 32767;
  EXPECT_NE(big.check().find("row 1 can overflow its 32-bit accumulator"), std::string::npos) << big.check();
  EXPECT_THROW(fw::encode_policy_blob(big), std::invalid_argument);
  // Weights in the padding: of a row (the inputs past cols) and of the last block's padding row.
  fw::QuantisedPolicy padded = q;
  padded.layers[0].weights[core::q15_weight_index(padded.layers[0].stride, 5, padded.layers[0].cols)] = 1;
  EXPECT_NE(padded.check().find("layer 1 has weights in its padding"), std::string::npos) << padded.check();
  padded = q;
  padded.layers[2].weights[core::q15_weight_index(padded.layers[2].stride, 3, 0)] = 1;  // 3 rows: row 4 pads
  EXPECT_NE(padded.check().find("layer 3 has weights in its padding"), std::string::npos) << padded.check();
  // And arrays of the wrong length (the row-by-row size of version 1).
  padded = q;
  padded.layers[2].weights.resize(std::size_t{3} * padded.layers[2].stride);
  EXPECT_NE(padded.check().find("layer 3 has arrays of the wrong length"), std::string::npos) << padded.check();
  // And one for another observation.
  fw::QuantisedPolicy wide = q;
  wide.mapping.space = core::ActionSpace::kFull;
  EXPECT_NE(wide.check().find("the firmware observes 73"), std::string::npos) << wide.check();
}

TEST(Export, AThesisPolicyIsRefused) {
  std::mt19937_64 rng(1);
  const Policy p{"thesis", env::ActionSpace::kTripod, Mlp({75, 8, 3}, Output::kTanh, rng), "test"};
  EXPECT_THROW(quantise_policy(p, random_observations(10, 75, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace boogie::train

namespace boogie::train {
namespace {

// The blob's format is the core's (core/policy_blob.hpp): its CRC is zlib's, and the core reads
// the shipped blob in place — the network it views is the loader's, array for array, and infers
// the same actions — while a flipped byte, a short file or a misaligned start are refused.
TEST(Export, TheCoreReadsTheShippedBlobInPlaceAsTheLoaderDoes) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> noise(1000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(core::crc32(noise.data(), noise.size()), static_cast<std::uint32_t>(::crc32(::crc32(0L, Z_NULL, 0), noise.data(), 1000)));

  std::ifstream in(BOOGIE_DEFAULT_POLICY, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(bytes.size(), 1000U);
  core::PolicyBlob blob;
  ASSERT_EQ(core::parse_policy_blob(bytes.data(), bytes.size(), blob).status, core::BlobStatus::kOk);
  const fw::QuantisedPolicy loaded = fw::decode_policy_blob(bytes, "default.bqn");
  const core::NetView<std::int16_t> v = loaded.view();
  ASSERT_EQ(blob.net.layers, v.layers);
  for (std::size_t l = 0; l < v.layers; ++l) {
    const auto& a = blob.net.layer[l];
    const auto& b = v.layer[l];
    ASSERT_EQ(a.rows, b.rows);
    ASSERT_EQ(a.stride, b.stride);
    EXPECT_TRUE(std::equal(a.weights, a.weights + core::q15_weight_count(a.rows, a.stride), b.weights)) << "layer " << l;
    EXPECT_TRUE(std::equal(a.bias, a.bias + a.rows, b.bias)) << "layer " << l;
    EXPECT_GE(reinterpret_cast<const std::uint8_t*>(a.weights), bytes.data());  // in place
    EXPECT_LT(reinterpret_cast<const std::uint8_t*>(a.weights), bytes.data() + bytes.size());
  }
  EXPECT_EQ(blob.mapping.period_ticks, loaded.mapping.period_ticks);
  EXPECT_EQ(blob.mapping.smoothing, loaded.mapping.smoothing);
  core::PolicyNet<std::int16_t> in_place(blob.net), copied(v);
  std::array<float, core::kMaxObservation> obs{};
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = 0.02f * static_cast<float>(i % 40) - 0.4f;
  EXPECT_EQ(in_place.infer(obs.data()), copied.infer(obs.data()));

  std::vector<std::uint8_t> b = bytes;
  b[b.size() / 3] ^= 0x01;
  EXPECT_EQ(core::parse_policy_blob(b.data(), b.size(), blob).status, core::BlobStatus::kCrc);
  EXPECT_EQ(core::parse_policy_blob(bytes.data(), 12, blob).status, core::BlobStatus::kTruncated);
  std::vector<std::uint8_t> shifted(bytes.size() + 1);
  std::copy(bytes.begin(), bytes.end(), shifted.begin() + 1);
  EXPECT_EQ(core::parse_policy_blob(shifted.data() + 1, bytes.size(), blob).status, core::BlobStatus::kMisaligned);
}

}  // namespace
}  // namespace boogie::train
