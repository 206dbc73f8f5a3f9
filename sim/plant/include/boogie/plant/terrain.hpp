// The ground the plant stands on: its kinds, their text spec ("rough:0.02", "slope:-15") and the
// height z(x, y) that the plant's heightfield samples and `boogie view` draws. Metres, radians.
// The robot starts at the origin facing +x; every kind is seeded, so a seed is one ground.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace boogie::plant {

enum class TerrainKind : std::uint8_t {
  kFlat,
  kRough,  ///< random heights on a kRoughCell_m grid, bilinear between them
  kSteps,  ///< blocks across the path (bands of constant x), alternately 0 and H high
  kSlope,  ///< a plane, uphill along +x for a positive angle
  kMixed,  ///< rough ground of H/2 on blocks of H/2
};

inline constexpr double kMaxTerrainHeight_m = 0.1;    ///< more than the 8 cm hip height: a wall
inline constexpr double kMaxSlope_deg = 30.0;
inline constexpr double kRoughCell_m = 0.1;           ///< rough: spacing of the random heights
inline constexpr double kStepMinLength_m = 0.25;      ///< steps: a block's length along x
inline constexpr double kStepMaxLength_m = 0.5;
inline constexpr double kStepFirstEdge_m = 0.35;      ///< steps: |x| of the first edge, clear of the feet at rest

struct TerrainConfig {
  TerrainKind kind = TerrainKind::kFlat;
  double height_m = 0.0;   ///< rough, steps, mixed: peak to peak
  double slope_rad = 0.0;  ///< slope
  std::uint64_t seed = 1;  ///< rough, steps, mixed: which ground
};

/// Parses "flat", "rough:H", "steps:H", "mixed:H" (H: metres peak to peak, in
/// (0, kMaxTerrainHeight_m]) or "slope:DEG" (|DEG| <= kMaxSlope_deg), keeping `terrain.seed`.
/// Returns the problem in one line ("terrain 'rough:-1': ..."), or empty when it parsed.
std::string parse_terrain(std::string_view text, TerrainConfig& terrain);

/// The spec as parse_terrain reads it ("flat", "rough:0.02", "slope:-15").
std::string terrain_spec(const TerrainConfig& terrain);

/// Whether the plant needs a heightfield for it (false: a plane).
constexpr bool is_heightfield(const TerrainConfig& t) { return t.kind != TerrainKind::kFlat && t.kind != TerrainKind::kSlope; }

/// The ground's height. Built once per plant (the steps' edges are drawn from the seed here).
class Terrain {
 public:
  explicit Terrain(const TerrainConfig& config);

  const TerrainConfig& config() const { return config_; }
  /// z of the ground under (x, y).
  double height(double x, double y) const;
  /// Whether the plant needs a heightfield (false: a plane).
  bool is_heightfield() const { return plant::is_heightfield(config_); }
  /// The heightfield's sample spacing: the steps' edges fall on its samples, so an edge is one
  /// sample wide; rough ground is sampled ten times per cell.
  double sample_step_m() const;
  /// The lowest and highest z the ground reaches.
  double min_height_m() const { return 0.0; }
  double max_height_m() const { return config_.height_m; }

 private:
  double rough(double x, double y, double height_m) const;
  double steps(double x, double height_m) const;

  TerrainConfig config_;
  std::vector<double> edges_m_;  ///< steps, mixed: the edges in +x, ascending (mirrored for −x)
};

}  // namespace boogie::plant
