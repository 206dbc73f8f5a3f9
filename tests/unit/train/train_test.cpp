// The learning machinery: gradients against finite differences, Adam, DDPG and TD3 on a problem
// with a known answer, the replay buffer, the policy and checkpoint files.
#include <atomic>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "boogie/train/agent.hpp"
#include "boogie/train/binary_io.hpp"
#include "boogie/train/mlp.hpp"
#include "boogie/train/policy.hpp"
#include "boogie/train/trainer.hpp"

namespace boogie::train {
namespace {

/// L = ½‖f(x) − t‖² summed over the batch.
double loss(const Mlp& net, const Matrix& x, const Matrix& t) { return 0.5 * (net.predict(x) - t).squaredNorm(); }

void check_gradients(Output output) {
  std::mt19937_64 rng(3);
  Mlp net({5, 7, 6, 3}, output, rng, 0.5);  // a final layer large enough to matter
  std::normal_distribution<double> n(0.0, 1.0);
  Matrix x(5, 4), t(3, 4);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = n(rng);
  for (Eigen::Index i = 0; i < t.size(); ++i) t.data()[i] = 0.5 * n(rng);
  const Matrix y = net.forward(x);
  const Matrix dx = net.backward(y - t);
  const double h = 1e-6;
  double worst = 0.0;
  // One parameter against its central difference.
  const auto check = [&](double& p, double analytic) {
    const double keep = p;
    p = keep + h;
    const double up = loss(net, x, t);
    p = keep - h;
    const double down = loss(net, x, t);
    p = keep;
    const double numeric = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(numeric - analytic) / std::max(1.0, std::abs(numeric)));
  };
  for (std::size_t k = 0; k < net.layers(); ++k) {
    for (Eigen::Index i = 0; i < net.weights()[k].size(); ++i) check(net.weights()[k].data()[i], net.weight_grads()[k].data()[i]);
    for (Eigen::Index i = 0; i < net.biases()[k].size(); ++i) check(net.biases()[k][i], net.bias_grads()[k][i]);
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {  // and the input's gradient (the actor's path through the critic)
    Matrix xp = x, xm = x;
    xp.data()[i] += h;
    xm.data()[i] -= h;
    worst = std::max(worst, std::abs((loss(net, xp, t) - loss(net, xm, t)) / (2 * h) - dx.data()[i]));
  }
  EXPECT_LT(worst, 1e-8);  // measured 1.5e-10 (docs/ARCHITECTURE.md, "Learning"): a wrong gradient term is off by 1e-2 or more
  std::printf("[figure] gradients vs central differences (%s output): worst error %.2e\n", output == Output::kTanh ? "tanh" : "linear", worst);
}

TEST(Mlp, GradientsMatchFiniteDifferences) {
  check_gradients(Output::kLinear);
  check_gradients(Output::kTanh);
}

TEST(Mlp, AdamFitsALine) {
  std::mt19937_64 rng(1);
  Mlp net({1, 16, 16, 1}, Output::kLinear, rng, 0.1);
  Adam adam(net, 1e-2);
  Matrix x(1, 32), t(1, 32);
  for (int i = 0; i < 32; ++i) {
    x(0, i) = -1.0 + 2.0 * i / 31.0;
    t(0, i) = 0.7 * x(0, i) - 0.2;
  }
  for (int step = 0; step < 2000; ++step) {
    const Matrix y = net.forward(x);
    net.backward((y - t) / 32.0);
    adam.step(net);
  }
  EXPECT_LT((net.predict(x) - t).cwiseAbs().maxCoeff(), 0.02);
}

// A one-step problem: reward −10·(a − 0.4)² whatever the observation (the critic's fit is good
// to about 0.02 there, which places its flat top within 0.1 of 0.4; the untrained actor says 0); every step is terminal, so
// Q(s, a) is the reward itself and the best action is 0.4.
void learns_the_best_action(Algo algo) {
  AgentConfig c;
  c.algo = algo;
  c.hidden = {32, 32};
  c.actor_lr = 1e-3;
  c.tau = 5e-3;
  c.batch = 64;
  Agent agent(2, 1, c, 5);
  ReplayBuffer replay(2, 1, 10000);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const std::vector<double> s{u(rng), u(rng)};
    const std::vector<double> a{u(rng)};
    replay.add(s, a, -10.0 * (a[0] - 0.4) * (a[0] - 0.4), s, true);
  }
  ReplayBuffer::Batch b;
  EXPECT_NEAR(agent.act({0.3, -0.5})[0], 0.0, 0.01);
  for (int i = 0; i < 4000; ++i) {
    replay.sample(64, rng, b);
    agent.update(b);
  }
  const double a = agent.act({0.3, -0.5})[0];
  EXPECT_NEAR(a, 0.4, 0.1) << (algo == Algo::kTd3 ? "TD3" : "DDPG");
}

TEST(Agent, DdpgFindsTheBestAction) { learns_the_best_action(Algo::kDdpg); }
TEST(Agent, Td3FindsTheBestAction) { learns_the_best_action(Algo::kTd3); }

TEST(Replay, KeepsTheNewestWhenFull) {
  ReplayBuffer r(1, 1, 3);
  for (int i = 0; i < 5; ++i) r.add({static_cast<double>(i)}, {0.0}, static_cast<double>(i), {0.0}, false);
  EXPECT_EQ(r.size(), 3U);
  std::mt19937_64 rng(1);
  ReplayBuffer::Batch b;
  r.sample(200, rng, b);
  EXPECT_GE(b.reward.minCoeff(), 2.0);  // 0 and 1 were overwritten
  EXPECT_EQ(b.reward.maxCoeff(), 4.0);
}

TEST(PolicyFile, RoundTripsAndRejectsWhatIsNotOne) {
  const auto dir = std::filesystem::temp_directory_path() / ("boogie-policy-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Agent agent(env::observation_size(env::Observation::kFirmware, env::ActionSpace::kTripod), 3, AgentConfig{}, 1);
  Policy p{"default", env::ActionSpace::kTripod, agent.actor(), "test"};
  save_policy(p, dir / "p.bin");
  const Policy q = load_policy(dir / "p.bin");
  std::vector<double> obs(p.observation_size(), 0.1);
  EXPECT_EQ(p.act(obs), q.act(obs));
  EXPECT_EQ(q.provenance, "test");
  EXPECT_THROW(q.act(std::vector<double>(5, 0.0)), std::invalid_argument);
  const auto error_of = [&](const std::filesystem::path& f) {
    try {
      load_policy(f);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // One flipped byte: the CRC. A truncated file, another file, a missing one.
  std::string bytes;
  {
    std::ifstream in(dir / "p.bin", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  std::ofstream(dir / "flipped.bin", std::ios::binary) << flipped;
  std::ofstream(dir / "short.bin", std::ios::binary) << bytes.substr(0, 10);
  std::ofstream(dir / "other.bin", std::ios::binary) << "not a policy at all, just text";
  EXPECT_NE(error_of(dir / "flipped.bin").find("corrupt (CRC-32 mismatch)"), std::string::npos);
  EXPECT_NE(error_of(dir / "short.bin").find("too short"), std::string::npos);
  EXPECT_NE(error_of(dir / "other.bin").find("wrong magic number"), std::string::npos);
  EXPECT_NE(error_of(dir / "missing.bin").find("cannot be read"), std::string::npos);
  // A network for the wrong environment.
  Agent wrong(10, 3, AgentConfig{}, 1);
  save_policy(Policy{"default", env::ActionSpace::kTripod, wrong.actor(), ""}, dir / "wrong.bin");
  EXPECT_NE(error_of(dir / "wrong.bin").find("network for 10 observations"), std::string::npos) << error_of(dir / "wrong.bin");
  std::filesystem::remove_all(dir);
}

// Found by tests/fuzz/fuzz_policy_file: a valid header naming layers of 100000 units built the
// network (80 GB) before finding that the file holds none of its weights; and an empty array
// was copied with memcpy from a null pointer (undefined, though of 0 bytes).
TEST(PolicyFile, RefusesLayersItsBytesDoNotHoldBeforeBuildingThem) {
  const auto header = [](const std::vector<int>& sizes) {
    BinaryWriter w("BOOGIEPL", 1);
    w.put_string("default");
    w.put<std::uint8_t>(static_cast<std::uint8_t>(env::ActionSpace::kTripod));
    w.put_string("");
    w.put_vector(sizes);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(Output::kTanh));
    return w.finish();
  };
  const auto error_of = [](std::string bytes) {
    try {
      parse_policy(std::move(bytes), "p.bin");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of(header({100000, 100000, 3})), "policy 'p.bin' truncated");
  EXPECT_EQ(error_of(header({})), "policy 'p.bin' has a network with 0 layer sizes");
}

// A checkpoint's networks are read and their shapes checked against its preset's before the
// agent (six networks, three optimisers) is built, so that one that does not hold them fails at
// once (fuzz_checkpoint ran 670 inputs/s building agents for them). The best actor, which
// policy() writes out as policy.bin, is checked as that file's reader checks it: it was taken
// unchecked, and a policy.bin of the wrong shape or without its tanh came out of the resumed run.
TEST(Checkpoint, ChecksItsNetworksAgainstThePresetBeforeBuildingTheAgent) {
  const TrainPreset preset = train_preset("default", Algo::kTd3);
  const std::vector<std::vector<int>> shapes = Agent::network_sizes(env::observation_size(preset.env.observation, preset.env.action_space),
                                                                    env::action_size(preset.env.action_space), preset.agent);
  std::mt19937_64 rng(3);
  const auto error_of = [](std::int32_t threads, const std::optional<Mlp>& best, const std::vector<Mlp>& networks, const char* physics = "ode") {
    BinaryWriter w("BOOGIECK", 3);
    w.put_string("default");
    w.put_string("flat");  // the training world: its ground, the curriculum's level, sim-to-real, the engine
    w.put<std::int32_t>(0);
    w.put_string("none");
    w.put_string(physics);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(Algo::kTd3));
    w.put<std::int32_t>(threads);
    w.put<std::uint64_t>(7);  // seed
    w.put<std::int32_t>(10);  // episodes
    w.put<double>(0.0);       // update credit
    w.put<std::uint64_t>(0);  // environment steps
    w.put<double>(-1e300);    // best score
    w.put<std::uint8_t>(best ? 1 : 0);
    if (best) w.put_mlp(*best);
    w.put_string("");  // provenance
    for (const Mlp& n : networks) w.put_mlp(n);
    try {
      Trainer::resume_from_bytes(w.finish(), "c.bin");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const Mlp actor(shapes[0], Output::kTanh, rng);
  const Mlp other({3, 4, 2}, Output::kTanh, rng);
  const std::string other_sizes = "checkpoint 'c.bin' has networks of other sizes than its configuration";
  EXPECT_EQ(error_of(1, std::nullopt, {}), "checkpoint 'c.bin' truncated");  // no networks
  EXPECT_EQ(error_of(0, std::nullopt, {}), "threads must be in 1..64");       // as before: the run's settings first
  EXPECT_EQ(error_of(1, std::nullopt, {other}), other_sizes);
  EXPECT_EQ(error_of(1, std::nullopt, {actor, actor, actor}), other_sizes);  // the third is a critic
  EXPECT_EQ(error_of(1, std::nullopt, {actor, actor}), "checkpoint 'c.bin' truncated");
  EXPECT_EQ(error_of(1, other, {}), other_sizes);
  EXPECT_EQ(error_of(1, Mlp(shapes[0], Output::kLinear, rng), {}), "checkpoint 'c.bin' has an actor without its tanh output");
  EXPECT_EQ(error_of(1, actor, {}), "checkpoint 'c.bin' truncated");  // a right best actor, then no networks
  EXPECT_EQ(error_of(1, std::nullopt, {}, "bullet"), "checkpoint 'c.bin' names an unknown physics engine 'bullet'");
}

// A checkpoint whose replay buffer has its next row (head) past the rows it holds: resumed, the
// next add() wrote past the buffer. Refused now, as any inconsistent replay buffer.
TEST(Checkpoint, RefusesAReplayHeadPastItsRows) {
  const auto dir = std::filesystem::temp_directory_path() / ("boogie-checkpoint-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    Trainer t(train_preset("default", Algo::kTd3), Algo::kTd3, 1, 7, 1);
    const std::atomic<bool> stop{true};
    t.run(dir, stop, {});  // stops at once: writes the checkpoint of an empty run
  }
  std::string bytes;
  {
    std::ifstream in(dir / "checkpoint.bin", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_EQ(Trainer::resume_from_bytes(bytes, "c.bin")->episodes_done(), 0);
  // The file ends: head, fill, the replay rows (none: their count), the history's count, CRC-32.
  const std::size_t head_at = bytes.size() - 4 - 4 * sizeof(std::uint64_t);
  const std::uint64_t head = 5000;
  std::memcpy(bytes.data() + head_at, &head, sizeof head);
  const std::uint32_t crc = crc32_of(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, sizeof crc);
  try {
    Trainer::resume_from_bytes(bytes, "c.bin");
    ADD_FAILURE() << "a replay head past its rows was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "checkpoint 'c.bin' has an inconsistent replay buffer");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace boogie::train
