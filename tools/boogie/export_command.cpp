#include "export_command.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "boogie/io/atomic_file.hpp"
#include "boogie/train/export.hpp"

namespace boogie::cli {

namespace {

struct ExportOptions {
  std::string policy;
  std::string out;
  int calibration_episodes = 20;
  int check_episodes = 50;
  std::uint64_t seed = 7000;
  int threads = 2;
  std::string ns = "boogie::policy_data";
};

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  io::AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

void run_export(const ExportOptions& o) {
  if (o.calibration_episodes < 1 || o.calibration_episodes > 1000) throw std::runtime_error("--calibration-episodes must be in 1..1000");
  if (o.check_episodes < 0 || o.check_episodes > 1000) throw std::runtime_error("--check-episodes must be in 0..1000");
  if (o.threads < 1 || o.threads > 64) throw std::runtime_error("--threads must be in 1..64");
  const train::Policy policy = train::load_policy(o.policy);
  if (train::env_preset(policy.preset).observation != env::Observation::kFirmware) {
    throw std::runtime_error("--policy " + o.policy + ": preset " + policy.preset +
                             " observes the trunk's position and velocity, which the firmware does not receive: only a default-preset policy can be exported");
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw std::runtime_error(io::write_error(o.out, ec.message()));
  std::fprintf(stderr, "export: calibrating on %d episodes (seeds %llu..)\n", o.calibration_episodes, static_cast<unsigned long long>(o.seed));
  const auto calibration = train::rollout_observations(policy, o.calibration_episodes, o.seed, o.threads);
  const fw::QuantisedPolicy q = train::quantise_policy(policy, calibration);
  const std::vector<std::uint8_t> blob = fw::encode_policy_blob(q);
  const std::filesystem::path dir(o.out);
  write_file(dir / "policy.bqn", std::string(blob.begin(), blob.end()));
  write_file(dir / "policy.hpp", train::policy_header(q, o.ns, std::filesystem::path(o.policy).filename().string()));
  const core::NetView<std::int16_t> view = q.view();
  std::printf("exported %s: %zu-", o.policy.c_str(), view.inputs());
  for (std::size_t l = 0; l < view.layers; ++l) std::printf("%u%s", view.layer[l].rows, l + 1 < view.layers ? "-" : "");
  std::printf(" network, %zu multiply-accumulates, int16 weights (a power-of-two scale per row), Q15 observation\n", view.macs());
  std::printf("  %s (%zu bytes) and %s\n", (dir / "policy.bqn").c_str(), blob.size(), (dir / "policy.hpp").c_str());
  if (o.check_episodes == 0) return;
  const std::uint64_t check_seed = o.seed + static_cast<std::uint64_t>(o.calibration_episodes);
  std::fprintf(stderr, "export: checking on %d more episodes (seeds %llu..)\n", o.check_episodes, static_cast<unsigned long long>(check_seed));
  const auto obs = train::rollout_observations(policy, o.check_episodes, check_seed, o.threads);
  std::printf("  max |action - float action| over %zu observations of rollouts: int16 (the firmware's inference) %.2e; simulated: "
              "int16 %.2e, int8 weights %.2e, int8 weights and activations %.2e\n",
              obs.size(), train::max_action_error(policy, q, obs), train::simulated_max_action_error(policy, calibration, obs, 16, 16),
              train::simulated_max_action_error(policy, calibration, obs, 8, 16), train::simulated_max_action_error(policy, calibration, obs, 8, 8));
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Turn a trained policy into the firmware's inference-only form: int16 weights with a\n"
      "power-of-two scale per row, activation scales from rollouts of the float policy, and the\n"
      "preset's action mapping. Writes DIR/policy.bqn (the versioned blob `boogie walk --policy`\n"
      "and the Linux firmware load) and DIR/policy.hpp (constexpr data for the MCU image), then\n"
      "reports how far the quantised actions are from the float ones on further rollouts.");
  cmd->add_option("--policy", o->policy, "the trained policy (policy.bin of `boogie train`; default preset only)")->required();
  cmd->add_option("--out", o->out, "output directory (created; policy.bqn and policy.hpp are replaced whole)")->required();
  cmd->add_option("--calibration-episodes", o->calibration_episodes, "episodes whose observations set the activation scales, 1..1000")
      ->capture_default_str();
  cmd->add_option("--check-episodes", o->check_episodes, "further episodes to measure the quantisation error on (200 observations each), 0..1000")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the first calibration episode; the check episodes follow")->capture_default_str();
  cmd->add_option("--threads", o->threads, "episodes run in parallel, 1..64")->capture_default_str();
  cmd->add_option("--namespace", o->ns, "C++ namespace of the header's data")->capture_default_str();
  cmd->callback([o] { run_export(*o); });
}

}  // namespace boogie::cli
