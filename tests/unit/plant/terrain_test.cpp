// The terrains: their spec, their heights, and the plant standing on them.
#include "boogie/plant/terrain.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "boogie/common/robot.hpp"

namespace boogie::plant {
namespace {

TerrainConfig parsed(const char* text, std::uint64_t seed = 7) {
  TerrainConfig t;
  t.seed = seed;
  const std::string problem = parse_terrain(text, t);
  EXPECT_EQ(problem, "") << text;
  return t;
}

struct Range {
  double lo = 1e9;
  double hi = -1e9;
};

/// The heights over a square of side `half` × 2 around (cx, 0), every `step`.
Range heights(const Terrain& t, double cx, double half, double step) {
  Range r;
  for (double x = cx - half; x <= cx + half; x += step) {
    for (double y = -half; y <= half; y += step) {
      const double z = t.height(x, y);
      r.lo = std::min(r.lo, z);
      r.hi = std::max(r.hi, z);
    }
  }
  return r;
}

TEST(Terrain, ParsesEveryKindAndWritesItBack) {
  EXPECT_EQ(parsed("flat").kind, TerrainKind::kFlat);
  const TerrainConfig rough = parsed("rough:0.02");
  EXPECT_EQ(rough.kind, TerrainKind::kRough);
  EXPECT_DOUBLE_EQ(rough.height_m, 0.02);
  EXPECT_EQ(rough.seed, 7u);  // parsing keeps the seed
  EXPECT_EQ(parsed("steps:0.03").kind, TerrainKind::kSteps);
  EXPECT_EQ(parsed("mixed:0.01").kind, TerrainKind::kMixed);
  const TerrainConfig down = parsed("slope:-15");
  EXPECT_EQ(down.kind, TerrainKind::kSlope);
  EXPECT_NEAR(down.slope_rad, -15.0 * robot::kDegToRad, 1e-12);
  for (const char* spec : {"flat", "rough:0.02", "steps:0.03", "mixed:0.01", "slope:-15", "slope:20"}) {
    EXPECT_EQ(terrain_spec(parsed(spec)), spec);
  }
}

TEST(Terrain, RefusesABadSpecInOneLineNamingTheProblem) {
  struct Bad {
    const char* spec;
    const char* problem;
  };
  for (const Bad& bad : {Bad{"rough:-1", "the height must be in (0, 0.1] metres"}, Bad{"rough:0.5", "the height must be in (0, 0.1] metres"},
                         Bad{"steps:abc", "steps needs its height, steps:H"}, Bad{"rough", "rough needs its height"},
                         Bad{"mixed:nan", "mixed needs its height"}, Bad{"slope:95", "the angle must be within +-30 degrees"},
                         Bad{"slope:", "slope needs its angle"}, Bad{"lava", "unknown (flat, rough:H"}}) {
    TerrainConfig t;
    t.kind = TerrainKind::kSlope;
    t.slope_rad = 0.1;
    const std::string problem = parse_terrain(bad.spec, t);
    EXPECT_NE(problem.find(std::string("terrain '") + bad.spec + "'"), std::string::npos) << problem;
    EXPECT_NE(problem.find(bad.problem), std::string::npos) << problem;
    EXPECT_EQ(problem.find('\n'), std::string::npos) << problem;
    EXPECT_EQ(t.kind, TerrainKind::kSlope) << bad.spec;  // the config is left as it was
    EXPECT_DOUBLE_EQ(t.slope_rad, 0.1) << bad.spec;
  }
}

TEST(Terrain, RoughGroundSpansItsPeakToPeakHeightAndTheSeedChoosesIt) {
  const Terrain a(parsed("rough:0.02", 1));
  const Range r = heights(a, 0.0, 2.0, 0.01);
  EXPECT_GE(r.lo, 0.0);
  EXPECT_LE(r.hi, 0.02);
  EXPECT_GT(r.hi - r.lo, 0.9 * 0.02);  // measured 0.0199 over 4 m x 4 m
  // Continuous (bilinear): over one sample of the heightfield it moves at most H per cell.
  for (double x = -1.0; x < 1.0; x += 0.003) {
    EXPECT_LE(std::abs(a.height(x + 0.001, 0.37) - a.height(x, 0.37)), 0.02 * 0.001 / kRoughCell_m * 1.0001);
  }
  const Terrain same(parsed("rough:0.02", 1));
  const Terrain other(parsed("rough:0.02", 2));
  int differ = 0;
  for (double x = 0.05; x < 2.0; x += 0.1) {
    EXPECT_DOUBLE_EQ(same.height(x, 0.3), a.height(x, 0.3));
    differ += other.height(x, 0.3) != a.height(x, 0.3) ? 1 : 0;
  }
  EXPECT_GE(differ, 18);
}

TEST(Terrain, StepsAreBlocksAcrossThePathClearOfTheStartOnTheSamples) {
  const Terrain t(parsed("steps:0.03", 4));
  EXPECT_TRUE(t.is_heightfield());
  // Flat under the robot at rest, then blocks of 0 and H, the same across y.
  const Range start = heights(t, 0.0, 0.34, 0.01);
  EXPECT_EQ(start.lo, 0.0);
  EXPECT_EQ(start.hi, 0.0);
  std::vector<double> edges;
  double last = t.height(0.0, 0.0);
  for (double x = 0.0; x < 6.0; x += 0.001) {
    const double z = t.height(x, 0.0);
    EXPECT_TRUE(z == 0.0 || z == 0.03) << x;
    EXPECT_EQ(t.height(x, 1.7), z);
    EXPECT_EQ(t.height(-x, -0.4), z);  // the same ground behind the start
    if (z != last) edges.push_back(x);
    last = z;
  }
  ASSERT_GE(edges.size(), 12u);
  EXPECT_NEAR(edges.front(), kStepFirstEdge_m, 0.003);
  for (std::size_t i = 1; i < edges.size(); ++i) {
    const double length = edges[i] - edges[i - 1];
    EXPECT_GE(length, kStepMinLength_m - 0.006);
    EXPECT_LE(length, kStepMaxLength_m + 0.006);
    const double samples = edges[i] / t.sample_step_m();
    EXPECT_NEAR(samples, std::round(samples), 0.21);  // on the heightfield's 5 mm samples
  }
  std::set<long> lengths_mm;
  for (std::size_t i = 1; i < edges.size(); ++i) lengths_mm.insert(std::lround((edges[i] - edges[i - 1]) * 1000.0));
  EXPECT_GE(lengths_mm.size(), 6u);  // drawn, not one length
}

TEST(Terrain, MixedGroundIsRoughBlocksWithinItsHeight) {
  const Terrain t(parsed("mixed:0.04", 5));
  const Range r = heights(t, 2.0, 2.0, 0.01);
  EXPECT_GE(r.lo, 0.0);
  EXPECT_LE(r.hi, 0.04);
  EXPECT_GT(r.hi - r.lo, 0.8 * 0.04);
  // On a block the ground is the block's 2 cm plus rough ground of 2 cm.
  const Range start = heights(t, 0.0, 0.3, 0.01);
  EXPECT_LE(start.hi, 0.02);
  EXPECT_GT(start.hi - start.lo, 0.01);
}

}  // namespace
}  // namespace boogie::plant
