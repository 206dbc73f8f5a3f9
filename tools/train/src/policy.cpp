#include "boogie/train/policy.hpp"

#include <stdexcept>
#include <utility>

#include "boogie/io/atomic_file.hpp"
#include "boogie/train/binary_io.hpp"

namespace boogie::train {

namespace {
constexpr char kMagic[9] = "BOOGIEPL";
constexpr std::uint32_t kVersion = 1;
}  // namespace

env::EnvConfig env_preset(const std::string& name) {
  if (name == "thesis") return env::EnvConfig::thesis();
  if (name == "default") return env::EnvConfig::project_default();
  throw std::runtime_error("unknown preset '" + name + "' (thesis or default)");
}

namespace {
/// The default preset's μ span before issue 21 (μ ∈ [0.75, 1.25]).
constexpr double kPreCommandMuSpan = 0.25;
}  // namespace

env::EnvConfig policy_preset(const Policy& p) {
  env::EnvConfig c = env_preset(p.preset);
  if (env::action_size(c.action_space) != env::action_size(p.action_space)) {
    throw std::runtime_error("the policy's action space is not its preset's");
  }
  if (!core::observes_command(p.action_space) && p.preset == "default") {
    // A policy from before the host's command: it walked at the speed its μ set.
    c.commands.on = false;
    c.residual.mu_span = kPreCommandMuSpan;
  }
  c.action_space = p.action_space;
  return c;
}

std::vector<double> Policy::act(const std::vector<double>& obs) const {
  if (obs.size() != observation_size()) {
    throw std::invalid_argument("policy: " + std::to_string(obs.size()) + " observations, the network takes " + std::to_string(observation_size()));
  }
  return actor.predict(obs);
}

void save_policy(const Policy& p, const std::filesystem::path& path) {
  BinaryWriter w(kMagic, kVersion);
  w.put_string(p.preset);
  w.put<std::uint8_t>(static_cast<std::uint8_t>(p.action_space));
  w.put_string(p.provenance);
  w.put_mlp(p.actor);
  io::AtomicFile f(path);
  f.write(w.finish());
  f.commit();
}

namespace {

Policy read_policy(BinaryReader& r) {
  Policy p;
  p.preset = r.get_string();
  if (p.preset != "thesis" && p.preset != "default") r.fail("names an unknown preset '" + p.preset + "'");
  const auto a = r.get<std::uint8_t>();
  if (a >= core::kActionSpaceCount) r.fail("has an unknown action space");
  p.action_space = static_cast<env::ActionSpace>(a);
  p.provenance = r.get_string();
  p.actor = r.get_mlp();
  const env::Observation o = env_preset(p.preset).observation;
  if (p.observation_size() != env::observation_size(o, p.action_space) || p.action_size() != env::action_size(p.action_space)) {
    r.fail("has a network for " + std::to_string(p.observation_size()) + " observations and " + std::to_string(p.action_size()) +
           " actions; its environment has " + std::to_string(env::observation_size(o, p.action_space)) + " and " +
           std::to_string(env::action_size(p.action_space)));
  }
  if (p.actor.output() != Output::kTanh) r.fail("has an actor without its tanh output");
  return p;
}

}  // namespace

Policy load_policy(const std::filesystem::path& path) {
  BinaryReader r(path, kMagic, kVersion, "policy");
  return read_policy(r);
}

Policy parse_policy(std::string bytes, const std::string& name) {
  BinaryReader r = BinaryReader::from_bytes(std::move(bytes), kMagic, kVersion, "policy '" + name + "'");
  return read_policy(r);
}

}  // namespace boogie::train
