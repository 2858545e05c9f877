// The exit-line measurements: occupancy of a hand-built frame, the crossing interpolation, the
// Shapiro–Wilk test against reference values and within bins of x, the correlation's spread over
// blocks, and snapshots that parse back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/measure/exit_line_probe.h"
#include "core/measure/fluctuations.h"
#include "core/measure/shapiro_wilk.h"
#include "core/measure/snapshot_writer.h"
#include "tests/unit/test_beads.h"

namespace siloflow::measure {
namespace {

TEST(ExitLineProbe, OccupancyOfAHandBuiltFrameIsTheExactCoveredFraction) {
  const double radius = 1.0, d = 0.1;
  ExitLineProbe probe({20, 2048, 1e-3}, radius, d);
  // A bead centred on the line (chord ±0.05) and one 0.03 cm above it (chord ±0.04); a third
  // too high to touch the line, and a fourth half outside the orifice.
  const std::vector<std::array<double, 2>> frame = {
      {0.0, 0.0}, {0.5, 0.03}, {-0.5, 0.06}, {0.99, 0.0}};
  const std::vector<std::array<double, 2>> chords = {{-0.05, 0.05}, {0.46, 0.54}, {0.94, 1.0}};
  const auto f = probe.covered_fraction(frame);
  ASSERT_EQ(f.size(), 2048u);
  const double w = 2.0 * radius / 2048;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double b0 = -radius + k * w, b1 = b0 + w;
    double covered = 0.0;
    for (const auto& c : chords) covered += std::max(0.0, std::min(b1, c[1]) - std::max(b0, c[0]));
    EXPECT_NEAR(f[k], covered / w, 1e-9) << "bin " << k;
  }
  probe.add_frame(frame);
  probe.add_frame({});
  const auto p = probe.result();
  EXPECT_EQ(p.frames, 2);
  EXPECT_NEAR(p.occupancy_phi[1024], 0.5, 1e-12);  // covered in one frame of two
}

TEST(ExitLineProbe, CrossingOfAFreelyFallingBeadIsExact) {
  auto config = testing::open_space_config();
  const double z0 = 0.3, v0 = -5.0, g = dem::kGravity_cm_s2;
  dem::Simulation sim(config,
                      {testing::bead_at(0, 0.0, testing::mid_gap_cm(config), z0, 2.0, 0.0, v0)}, 1);
  sim.set_orifice_open(true);
  sim.advance(20000);
  const auto crossings = sim.take_crossings();
  ASSERT_EQ(crossings.size(), 1u);  // counted once
  // z0 + v0 t − g t²/2 = 0
  const double t = (v0 + std::sqrt(v0 * v0 + 2.0 * g * z0)) / g;
  EXPECT_NEAR(crossings[0].time_s, t, 1e-12);
  EXPECT_NEAR(crossings[0].vz_cm_s, v0 - g * t, 1e-9);
  EXPECT_NEAR(crossings[0].x_cm, 2.0 * t, 1e-12);
  EXPECT_NEAR(crossings[0].vx_cm_s, 2.0, 1e-12);
}

// Reference values: scipy.stats.shapiro of SciPy 1.10.1 (Debian 12 python3-scipy), which runs the
// same AS R94 algorithm, on the samples below.
TEST(ShapiroWilk, MatchesScipy) {
  struct Case {
    std::vector<double> sample;
    double w, p;
  };
  std::vector<double> sines, exponential;
  for (int i = 1; i <= 30; ++i) sines.push_back(std::sin(i) * i);
  for (int i = 1; i <= 60; ++i) exponential.push_back(-std::log(1.0 - (i - 0.5) / 60.0));
  const std::vector<Case> cases = {
      {{2.1, 3.4, 1.9, 5.6, 4.4, 3.8, 2.7, 4.9, 3.1, 6.2, 2.5}, 0.9462722540, 0.5967659354},
      {sines, 0.9858821630, 0.9512315989},
      {exponential, 0.8349753022, 1.128594477e-06},
      {{0.3, 1.1, -0.4, 2.2, 0.9, -1.3, 0.05, 1.7}, 0.9883073568, 0.99202317},
      {{1.0, 2.0, 4.0}, 0.9642857313, 0.636885643},
  };
  for (const auto& c : cases) {
    const auto r = shapiro_wilk(c.sample);
    EXPECT_NEAR(r.w, c.w, 1e-4) << "n = " << c.sample.size();
    EXPECT_NEAR(r.p_value, c.p, 1e-4) << "n = " << c.sample.size();
    EXPECT_EQ(r.n, static_cast<int>(c.sample.size()));
  }
  EXPECT_THROW(shapiro_wilk({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(shapiro_wilk({3.0, 3.0, 3.0, 3.0}), std::invalid_argument);
}

TEST(ShapiroWilk, SubsamplesLargeSamplesReproducibly) {
  std::vector<double> big;
  for (int i = 0; i < 12000; ++i) big.push_back(std::sin(0.37 * i) + 0.01 * (i % 7));
  const auto a = shapiro_wilk_subsampled(big, 3), b = shapiro_wilk_subsampled(big, 3);
  EXPECT_EQ(a.n, 5000);
  EXPECT_EQ(a.w, b.w);
  EXPECT_EQ(a.p_value, b.p_value);
}

// 20 bins of 400 deviations each, Gaussian within each bin, their spread growing from the centre
// to the edges (σ from 1 to 4, as at the orifice): pooled, a mixture of normals of different
// widths, which Shapiro–Wilk rejects at n = 5000; bin by bin they are normal. Of Gaussian bins
// the count with p > 0.05 is Binomial(20, 0.95): at least 16 with probability 0.98 (the seed is
// fixed, so the test is repeatable). Uniform deviations in the same bins fail the test in nearly
// every bin (Shapiro–Wilk's power against a uniform sample of 400 is above 0.99).
TEST(NormalityWithinBins, GaussianBinsOfDifferentSpreadPassWhereThePooledTestFails) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  constexpr std::size_t kBins = 20;
  std::vector<VelocityDeviation> gaussian, flat;
  std::vector<double> pooled_dvz;
  for (std::size_t k = 0; k < kBins; ++k) {
    const double sigma = 1.0 + 3.0 * std::abs((k + 0.5) / kBins * 2.0 - 1.0);
    for (int i = 0; i < 400; ++i) {
      gaussian.push_back({k, sigma * normal(rng), sigma * normal(rng)});
      pooled_dvz.push_back(gaussian.back().dvz_cm_s);
      flat.push_back({k, sigma * uniform(rng), sigma * uniform(rng)});
    }
  }
  EXPECT_LT(shapiro_wilk_subsampled(pooled_dvz).p_value, 0.05);
  const auto g = normality_within_bins(gaussian, kBins);
  EXPECT_EQ(g.bins_tested, 20);
  EXPECT_GE(g.bins_normal_dvx, 16);
  EXPECT_GE(g.bins_normal_dvz, 16);
  const auto u = normality_within_bins(flat, kBins);
  EXPECT_LE(u.bins_normal_dvx, 2);
  EXPECT_LE(u.bins_normal_dvz, 2);
  // Bins with fewer than 20 crossings are not tested.
  EXPECT_EQ(normality_within_bins({gaussian.begin(), gaussian.begin() + 419}, kBins).bins_tested,
            1);
}

// The jackknife over blocks against the known spread of Pearson's r, (1 − ρ²)/√n for n
// independent normal pairs of correlation ρ. With 64 groups the jackknife's own relative error is
// about 1/√(2 · 63) = 9 %, so ±30 % is over 3σ (the seed is fixed: repeatable). The same pairs
// each repeated four times in a row, as crossings that come in clusters: r is unchanged, and its
// spread is that of the 1600 distinct pairs, twice what 6400 independent ones would give.
TEST(CorrelationOverBlocks, GivesTheSpreadOfIndependentPairsAndOfClusteredOnes) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double rho = 0.3;
  const auto pair = [&] {
    const double x = normal(rng);
    return VelocityDeviation{0, x, rho * x + std::sqrt(1 - rho * rho) * normal(rng)};
  };
  std::vector<VelocityDeviation> independent, clustered;
  for (int i = 0; i < 6400; ++i) independent.push_back(pair());
  for (int i = 0; i < 1600; ++i) clustered.insert(clustered.end(), 4, pair());
  const auto a = correlation_over_blocks(independent, 64).value();
  const double spread = (1 - rho * rho) / std::sqrt(6400.0);
  EXPECT_EQ(a.groups, 64);
  EXPECT_NEAR(a.r, rho, 3 * spread);
  EXPECT_NEAR(a.standard_error / spread, 1.0, 0.3);
  const auto b = correlation_over_blocks(clustered, 64).value();
  EXPECT_NEAR(b.r, rho, 3 * 2 * spread);
  EXPECT_NEAR(b.standard_error / (2 * spread), 1.0, 0.3);
  EXPECT_FALSE(correlation_over_blocks(independent, 1));
  EXPECT_FALSE(correlation_over_blocks({independent.begin(), independent.begin() + 11}, 4));
}

// δv about the fitted v_z profile and the binned v_x: a bead on the fitted profile has δv_z = 0,
// and the bin of x follows from the bins' count over |x| ≤ R; beads at or past the edge are left
// out.
TEST(VelocityDeviations, AreTakenAboutTheFittedProfileInTheBinOfX) {
  ProfileFit fit{};
  fit.centre.value = 50.0;  // cm/s
  fit.exponent.value = 0.5;
  const double radius = 1.0;
  const std::vector<double> vx = {-2.0, 0.0, 0.0, 2.0};
  const std::vector<dem::ExitCrossing> crossings = {
      {0.0, 1, 0.0, 1.0, -50.0},                            // centre, on the profile
      {0.0, 2, 0.8, 3.0, -50.0 * std::sqrt(1 - 0.64) - 4},  // last bin, 4 cm/s faster
      {0.0, 3, 1.0, 0.0, -10.0},                            // on the edge: left out
  };
  const auto d = velocity_deviations(crossings, vx, fit, radius);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].bin, 2u);
  EXPECT_NEAR(d[0].dvz_cm_s, 0.0, 1e-12);
  EXPECT_NEAR(d[0].dvx_cm_s, 1.0, 1e-12);
  EXPECT_EQ(d[1].bin, 3u);
  EXPECT_NEAR(d[1].dvz_cm_s, 4.0, 1e-12);
  EXPECT_NEAR(d[1].dvx_cm_s, 1.0, 1e-12);
}

TEST(Snapshot, DumpParsesBackWithTheHeaderOvitoExpects) {
  const std::vector<dem::BeadState> beads = {testing::bead_at(7, 0.1, 0.055, 0.3, 1, 2, 3),
                                             testing::bead_at(9, -0.2, 0.052, 0.5)};
  const auto dir = std::filesystem::temp_directory_path() / "siloflow_snapshot_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "frame.dump").string();
  write_lammps_dump(path, {120, 0.25, 0.05, 0.11, 10.0, &beads});
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 11u + 2u);  // 11 header lines, 2 beads
  EXPECT_EQ(lines[0], "ITEM: TIMESTEP");
  EXPECT_EQ(lines[1], "120");
  EXPECT_EQ(lines[4], "ITEM: NUMBER OF ATOMS");
  EXPECT_EQ(lines[5], "2");
  EXPECT_EQ(lines[6], "ITEM: BOX BOUNDS ff ff ff");
  EXPECT_EQ(lines[10], "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz");
  std::istringstream row(lines[11]);
  std::vector<double> cols;
  for (double v; row >> v;) cols.push_back(v);
  ASSERT_EQ(cols.size(), 12u);
  EXPECT_EQ(cols[0], 7);
  EXPECT_EQ(cols[1], 1);  // type: a bead
  EXPECT_DOUBLE_EQ(cols[2], 0.05);
  EXPECT_DOUBLE_EQ(cols[5], 0.3);
  EXPECT_DOUBLE_EQ(cols[8], 3.0);
  EXPECT_EQ(lines[12].substr(0, 2), "9 ");
  write_walls(dir.string(), dem::build_walls({}, true, 10.0), 0.11);
  std::ifstream vtk(dir / "walls.vtk");
  std::string first;
  std::getline(vtk, first);
  EXPECT_EQ(first, "# vtk DataFile Version 3.0");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace siloflow::measure
