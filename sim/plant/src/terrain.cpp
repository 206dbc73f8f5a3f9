#include "boogie/plant/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "boogie/common/robot.hpp"

namespace boogie::plant {

namespace {

/// SplitMix64's finaliser: a well-mixed 64-bit value of its input (a stateless hash, so a height
/// needs no table and the ground has no edge).
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// U[0, 1) from the seed and two integer coordinates.
double uniform(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t h = mix(mix(mix(seed) + static_cast<std::uint64_t>(i)) + static_cast<std::uint64_t>(j));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

bool parse_number(std::string_view text, double& value) {
  const std::string s(text);
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(value);
}

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

struct HeightKind {
  std::string_view name;
  TerrainKind kind;
};
constexpr HeightKind kHeightKinds[] = {{"rough", TerrainKind::kRough}, {"steps", TerrainKind::kSteps}, {"mixed", TerrainKind::kMixed}};

}  // namespace

std::string parse_terrain(std::string_view text, TerrainConfig& terrain) {
  const std::string quoted = "terrain '" + std::string(text) + "'";
  if (text == "flat") {
    terrain.kind = TerrainKind::kFlat;
    return {};
  }
  const std::size_t colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  const std::string_view value = colon == std::string_view::npos ? std::string_view{} : text.substr(colon + 1);
  double number = 0.0;
  if (name == "slope") {
    if (!parse_number(value, number)) return quoted + ": slope needs its angle in degrees, slope:DEG (negative: downhill along +x)";
    if (!(std::abs(number) <= kMaxSlope_deg)) return quoted + ": the angle must be within +-" + format_number(kMaxSlope_deg) + " degrees";
    terrain.kind = TerrainKind::kSlope;
    terrain.slope_rad = number * robot::kDegToRad;
    terrain.height_m = 0.0;
    return {};
  }
  for (const HeightKind& k : kHeightKinds) {
    if (name != k.name) continue;
    if (!parse_number(value, number)) return quoted + ": " + std::string(k.name) + " needs its height, " + std::string(k.name) + ":H with H in metres peak to peak";
    if (!(number > 0.0 && number <= kMaxTerrainHeight_m)) {
      return quoted + ": the height must be in (0, " + format_number(kMaxTerrainHeight_m) + "] metres peak to peak";
    }
    terrain.kind = k.kind;
    terrain.height_m = number;
    terrain.slope_rad = 0.0;
    return {};
  }
  return quoted + ": unknown (flat, rough:H, steps:H, mixed:H with H in metres, or slope:DEG)";
}

std::string terrain_spec(const TerrainConfig& terrain) {
  switch (terrain.kind) {
    case TerrainKind::kFlat: return "flat";
    case TerrainKind::kSlope: return "slope:" + format_number(terrain.slope_rad / robot::kDegToRad);
    case TerrainKind::kRough: return "rough:" + format_number(terrain.height_m);
    case TerrainKind::kSteps: return "steps:" + format_number(terrain.height_m);
    case TerrainKind::kMixed: return "mixed:" + format_number(terrain.height_m);
  }
  return "flat";
}

Terrain::Terrain(const TerrainConfig& config) : config_(config) {
  if (config_.kind != TerrainKind::kSteps && config_.kind != TerrainKind::kMixed) return;
  // Edges out to the heightfield's 10 m, each block U(0.25, 0.5) m long, on the samples.
  const double step = sample_step_m();
  double x = kStepFirstEdge_m;
  for (std::int64_t k = 0; x < 10.0 && k < 64; ++k) {
    edges_m_.push_back(std::round(x / step) * step);
    x += kStepMinLength_m + (kStepMaxLength_m - kStepMinLength_m) * uniform(config_.seed, k, -1);
  }
}

double Terrain::sample_step_m() const {
  return config_.kind == TerrainKind::kRough ? 0.1 * kRoughCell_m : 0.005;
}

double Terrain::rough(double x, double y, double height_m) const {
  const double u = x / kRoughCell_m;
  const double v = y / kRoughCell_m;
  const double fu = std::floor(u);
  const double fv = std::floor(v);
  const auto i = static_cast<std::int64_t>(fu);
  const auto j = static_cast<std::int64_t>(fv);
  const double a = u - fu;
  const double b = v - fv;
  const std::uint64_t s = config_.seed;
  const double z = (1 - a) * (1 - b) * uniform(s, i, j) + a * (1 - b) * uniform(s, i + 1, j) + (1 - a) * b * uniform(s, i, j + 1) +
                   a * b * uniform(s, i + 1, j + 1);
  return height_m * z;
}

double Terrain::steps(double x, double height_m) const {
  const auto crossed = std::upper_bound(edges_m_.begin(), edges_m_.end(), std::abs(x)) - edges_m_.begin();
  return crossed % 2 == 1 ? height_m : 0.0;
}

double Terrain::height(double x, double y) const {
  switch (config_.kind) {
    case TerrainKind::kFlat: return 0.0;
    case TerrainKind::kSlope: return x * std::tan(config_.slope_rad);
    case TerrainKind::kRough: return rough(x, y, config_.height_m);
    case TerrainKind::kSteps: return steps(x, config_.height_m);
    case TerrainKind::kMixed: return steps(x, 0.5 * config_.height_m) + rough(x, y, 0.5 * config_.height_m);
  }
  return 0.0;
}

}  // namespace boogie::plant
