// The claims of `siloflow validate` on made-up runs whose answer is known: each verdict (pass,
// fail, not resolved, not run) must come out where it should, and the plans must hold together.
#include "client/validate_claims.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "client/units.h"
#include "client/validate_plan.h"
#include "core/measure/fluctuations.h"
#include "wire/run_report.h"

namespace siloflow::cli {
namespace {

v1::RunResult run(double beta, double radius, double gap, double mu, double q, double sem) {
  v1::RunResult r;
  auto* s = r.mutable_summary();
  s->set_hopper_angle_deg(beta);
  s->set_orifice_radius_cm(radius);
  s->set_gap_over_d(gap);
  s->set_plate_friction(mu);
  s->set_diameter_cm(0.1);
  s->set_flow_rate_mean_beads_per_s(q);
  s->set_flow_rate_sem_beads_per_s(sem);
  return r;
}

Verdict verdict(const std::string& id, const ValidationData& data) {
  const auto& claims = validation_claims();
  const auto it =
      std::find_if(claims.begin(), claims.end(), [&](const Claim& c) { return c.id == id; });
  EXPECT_NE(it, claims.end()) << id;
  return it->check(data).verdict;
}

// Q(30°) against Q(0°): 300 beads/s apart with s.e.m. 20 is resolved (15σ); 30 apart is not.
TEST(ValidateClaims, AHopperDifferenceIsResolvedAtTwoSigmaOrNot) {
  ValidationData d;
  d.runs["fig2b"] = {run(0, 1, 1.1, 0.23, 2300, 20), run(30, 1, 1.1, 0.23, 2000, 20)};
  EXPECT_EQ(verdict("fig2b.hopper_slower", d), Verdict::pass);
  EXPECT_EQ(verdict("fig2b.steep_hopper", d), Verdict::not_run);  // no β = 60° run
  d.runs["fig2b"][1] = run(30, 1, 1.1, 0.23, 2600, 20);
  EXPECT_EQ(verdict("fig2b.hopper_slower", d), Verdict::fail);
  d.runs["fig2b"][1] = run(30, 1, 1.1, 0.23, 2270, 20);
  EXPECT_EQ(verdict("fig2b.hopper_slower", d), Verdict::not_resolved);
}

// The peers' 6996 ± 100 and 6984 ± 115: 7100 ± 50 is within 2σ of both, 7500 ± 50 of neither.
TEST(ValidateClaims, TheStandardCaseIsWithinTwoSigmaOfThePeersOrNot) {
  ValidationData d;
  EXPECT_EQ(verdict("peers", d), Verdict::not_run);
  d.runs["peers"] = {run(0, 1, 1.1, 0.23, 7100, 50)};
  EXPECT_EQ(verdict("peers", d), Verdict::pass);
  d.runs["peers"] = {run(0, 1, 1.1, 0.23, 7500, 50)};
  EXPECT_EQ(verdict("peers", d), Verdict::fail);
}

// The width check pairs each hopper angle's runs at W and 2 W, whatever their order: the flat
// pair within 2σ (9000 ± 60 against 9100 ± 60: 1.2σ) passes, and a hopper pair 600 apart (7σ)
// fails the claim.
TEST(ValidateClaims, TheWidthCheckComparesEachAngleAtTwoWidths) {
  auto at_width = [](v1::RunResult r, double width_cm) {
    r.mutable_summary()->set_width_cm(width_cm);
    return r;
  };
  ValidationData d;
  EXPECT_EQ(verdict("width", d), Verdict::not_run);
  d.runs["width"] = {at_width(run(0, 1.2, 1.1, 0.23, 9100, 60), 12),
                     at_width(run(0, 1.2, 1.1, 0.23, 9000, 60), 6)};
  EXPECT_EQ(verdict("width", d), Verdict::pass);
  d.runs["width"].push_back(at_width(run(30, 1.2, 1.1, 0.23, 9300, 60), 6));
  d.runs["width"].push_back(at_width(run(30, 1.2, 1.1, 0.23, 8700, 60), 12));
  EXPECT_EQ(verdict("width", d), Verdict::fail);
}

// dQ/dε from a weighted straight line: +1000 beads/s per d over 0.25 d with s.e.m. 10 is resolved.
TEST(ValidateClaims, ATrendOverTheGapHasTheSignOfItsSlope) {
  ValidationData d;
  d.runs["fig7"] = {run(0, 2.05, 1.05, 0, 3000, 10),   run(0, 2.05, 1.30, 0, 3250, 10),
                    run(0, 2.05, 1.05, 0.4, 2500, 10), run(0, 2.05, 1.30, 0.4, 2400, 10),
                    run(0, 2.05, 1.05, 0.8, 1500, 10), run(0, 2.05, 1.30, 0.8, 1505, 10)};
  EXPECT_EQ(verdict("fig8.mu0", d), Verdict::pass);
  EXPECT_EQ(verdict("fig8.moderate", d), Verdict::pass);
  EXPECT_EQ(verdict("fig8.high", d), Verdict::not_resolved);  // +20 ± 57 per d
  EXPECT_EQ(verdict("fig7.friction", d), Verdict::pass);
  EXPECT_EQ(verdict("fig7.gap", d), Verdict::pass);  // 250 over ε against 1495 over μ_w
}

const Claim& claim(const std::string& id) {
  const auto& claims = validation_claims();
  const auto it =
      std::find_if(claims.begin(), claims.end(), [&](const Claim& c) { return c.id == id; });
  if (it == claims.end()) throw std::out_of_range("no claim " + id);
  return *it;
}

// 50 beads/s apart with s.e.m. 20 each (1.8σ) is not resolved, and the claim names both points.
// A second seed at each (2310 and 2240 ± 20) pools to 2305 and 2245 ± 14: 60 ± 20, resolved (3σ).
TEST(ValidateClaims, AnUnresolvedDifferenceNamesItsPointsAndFurtherSeedsArePooled) {
  ValidationData d;
  d.runs["fig2b"] = {run(0, 1, 1.1, 0.23, 2300, 20), run(30, 1, 1.1, 0.23, 2250, 20)};
  const ClaimResult before = claim("fig2b.hopper_slower").check(d);
  EXPECT_EQ(before.verdict, Verdict::not_resolved);
  ASSERT_EQ(before.to_repeat.size(), 2u);
  EXPECT_TRUE(same_point(before.to_repeat[0], {0, 1, 1.1, 0.23}));
  EXPECT_TRUE(same_point(before.to_repeat[1], {30, 1, 1.1, 0.23}));
  d.runs["fig2b"].push_back(run(0, 1, 1.1, 0.23, 2310, 20));
  d.runs["fig2b"].push_back(run(30, 1, 1.1, 0.23, 2240, 20));
  const ClaimResult after = claim("fig2b.hopper_slower").check(d);
  EXPECT_EQ(after.verdict, Verdict::pass) << after.value;
  EXPECT_NE(after.value.find("-60 ± 20 (2 seeds each)"), std::string::npos) << after.value;
  EXPECT_TRUE(after.to_repeat.empty());
}

// Repeats serve the differences they were run for: the fits see each point's first seed only, so
// two radii run with two seeds are two radii to the law, too few to correlate with.
TEST(ValidateClaims, TheFitsTakeEachPointsFirstSeedOnly) {
  ValidationData d;
  for (double scatter : {0.99, 1.01}) {  // seed 1, then seed 2
    for (double beta : {0.0, 30.0}) {
      for (double radius : {0.4, 0.5}) {
        v1::RunResult r = run(beta, radius, 1.1, 0.23, 2000 * radius * scatter, 20);
        auto* s = r.mutable_summary();
        s->set_a(0.5), s->set_b(0.5), s->set_phi_c(0.7 * scatter);
        s->set_v_c_cm_s(std::sqrt(2 * 1.1 * 981 * radius) * scatter);
        d.runs["fig2b"].push_back(r);
      }
    }
  }
  ASSERT_EQ(d.first_seed("fig2b").size(), 4u);
  EXPECT_EQ(d.first_seed("fig2b")[0].summary().flow_rate_mean_beads_per_s(), 2000 * 0.4 * 0.99);
  const auto fits = d.fits("fig2b");
  ASSERT_EQ(fits.groups_size(), 2);
  for (const auto& g : fits.groups()) EXPECT_EQ(g.runs_size(), 2) << g.hopper_angle_deg();
  const ClaimResult r = claim("fig2b.pearson").check(d);
  EXPECT_EQ(r.verdict, Verdict::not_run) << r.value;
}

// A fig6 run whose crossings come in clusters of `cluster` alike (R = 1 cm, the fitted v_z
// profile 50 (1 − (x/R)²)^0.5 cm/s, v_x 0 in every bin), δv_z = ρ δv_x + noise, 32 blocks, 2560
// crossings.
v1::RunResult clustered_fluctuations(double rho, int cluster, unsigned seed) {
  v1::RunResult r = run(30, 1.0, 1.1, 0.23, 20000, 100);
  r.mutable_summary()->set_v_c_cm_s(50), r.mutable_summary()->set_a(0.5);
  auto* report = r.mutable_report();
  for (int k = 0; k < 20; ++k) report->mutable_profiles()->add_vx_cm_s(0);
  for (int b = 0; b < 32; ++b) report->mutable_flow_rate()->add_blocks();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 3.0);
  std::uniform_real_distribution<double> across(-0.95, 0.95);
  auto* c = report->mutable_crossings();
  for (int i = 0; i < 2560 / cluster; ++i) {
    const double x = across(rng), dvx = normal(rng);
    const double dvz = rho * dvx + std::sqrt(1 - rho * rho) * normal(rng);
    for (int k = 0; k < cluster; ++k) {
      c->add_t_s(1e-4 * c->t_s_size()), c->add_x_cm(x), c->add_vx_cm_s(dvx);
      c->add_vz_cm_s(-(dvz + 50 * std::sqrt(1 - x * x)));
    }
  }
  const auto deviations = wire::velocity_deviations(r);
  auto* f = report->mutable_fluctuations();
  f->set_samples(static_cast<int>(deviations.size()));
  f->set_correlation(measure::correlation_over_blocks(deviations, 32).value().r);
  return r;
}

// Crossings in clusters of four, uncorrelated: r spreads as 640 independent ones would, some
// 0.040, so a test at 2/√n (0.040 for 2560) would fail about a third of such runs; the claim's
// |r| < 0.1 is 2.5σ of that spread, and of 20 runs (fixed seeds: repeatable) at least 4 lie
// beyond 2/√n and at most 1 fails (Binomial(20, 0.012): 2 or more with probability 0.02). A real
// correlation (ρ = 0.5) fails.
TEST(ValidateClaims, AWeakCorrelationPassesWhateverTheCrossingsClusters) {
  ValidationData d;
  int beyond_iid = 0, failed = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    d.runs["fig6"] = {clustered_fluctuations(0.0, 4, seed)};
    const double r = d.runs["fig6"][0].report().fluctuations().correlation();
    beyond_iid += std::abs(r) > 2 / std::sqrt(2560.0) ? 1 : 0;
    const ClaimResult none = claim("fig6.uncorrelated").check(d);
    EXPECT_NE(none.value.find("32 blocks"), std::string::npos) << none.value;
    failed += none.verdict == Verdict::fail ? 1 : 0;
  }
  EXPECT_GE(beyond_iid, 4);
  EXPECT_LE(failed, 1);
  d.runs["fig6"] = {clustered_fluctuations(0.5, 4, 1)};
  const ClaimResult strong = claim("fig6.uncorrelated").check(d);
  EXPECT_EQ(strong.verdict, Verdict::fail) << strong.value;
}

const Study& study_named(const ValidationPlan& plan, const std::string& name) {
  const auto it = std::find_if(plan.studies.begin(), plan.studies.end(),
                               [&](const Study& s) { return s.name == name; });
  if (it == plan.studies.end()) throw std::runtime_error("no study " + name);
  return *it;
}

// The points repeated with another seed are the study's at those axes, and only those.
TEST(ValidatePlan, APointRepeatedWithAnotherSeedIsTheSameRunOptionsButTheSeed) {
  const ValidationPlan quick = validation_plan(ValidationScale::quick);
  const Study& fig2b = study_named(quick, "fig2b");
  const auto again = with_seed(fig2b, {{30, 1.2, 1.10, 0.23}, {0, 1.2, 1.10, 0.23}}, 3);
  ASSERT_EQ(again.size(), 2u);  // in the study's order: β = 0° first
  EXPECT_TRUE(same_point(again[0].axes, {0, 1.2, 1.10, 0.23}));
  EXPECT_EQ(again[0].options.seed, 3u);
  EXPECT_EQ(again[0].options.width, "12cm");  // W = 2 × 2.5 D
  EXPECT_NE(again[0].label.find(", seed 3"), std::string::npos);
  EXPECT_EQ(quick.max_seeds, 1);
  EXPECT_EQ(validation_plan(ValidationScale::paper).max_seeds, 3);
}

TEST(ValidateClaims, NoRunsAtAllLeaveEveryClaimNotRun) {
  for (const auto& claim : validation_claims()) {
    EXPECT_EQ(claim.check({}).verdict, Verdict::not_run) << claim.id;
  }
}

// Every claim reads a study the quick and paper plans run; every point is a valid run; the quick
// silo is twice the narrowest of Mankoc's rule (R = 2.1 cm: W = 2 max(2.5 D, D + 30 d) = 21 cm),
// filled to W/2.
TEST(ValidatePlan, EveryClaimHasItsStudyAndEveryPointIsAValidRun) {
  for (auto scale : {ValidationScale::tiny, ValidationScale::quick, ValidationScale::paper}) {
    const auto plan = validation_plan(scale);
    for (const auto& claim : validation_claims()) {
      const bool has = std::any_of(plan.studies.begin(), plan.studies.end(),
                                   [&](const Study& s) { return s.name == claim.figure; });
      EXPECT_TRUE(has || (claim.figure == "width" && scale != ValidationScale::quick) ||
                  (claim.figure == "peers" && scale == ValidationScale::tiny))
          << claim.id << " at " << to_string(scale);
    }
    for (const auto& study : plan.studies) {
      for (const auto& point : study.points)
        EXPECT_NO_THROW(point.options.resolve()) << point.label;
    }
  }
  int sized = 0;
  // The plan is kept by name: a range-for over a temporary's member would read freed memory.
  const ValidationPlan quick = validation_plan(ValidationScale::quick);
  for (const auto& p : study_named(quick, "fig2b").points) {
    if (p.options.radius == "2.1cm") {
      EXPECT_EQ(p.options.width, "21cm");
      EXPECT_EQ(p.options.beads, 24188);  // 0.95 × 21 × 10.5 cm² / ((√3/2) d²)
      ++sized;
    }
  }
  EXPECT_EQ(sized, 3);  // β = 0°, 30°, 60°
  EXPECT_THROW(parse_validation_scale("huge"), UsageError);
}

// The flow takes some 0.1 s to become steady (validate_plan.cc): the quick and paper points skip
// about 0.15 s of it, in blocks from Q ∝ R^{3/2}; tiny's runs and the peers' standard case the
// default 5, as the peers.
TEST(ValidatePlan, TheQuickAndPaperPointsSkipTheFirst150msOfFlow) {
  const std::map<double, int> blocks_at_radius = {{0.6, 7},   {0.9, 13}, {1.2, 19},
                                                  {1.5, 26},  {1.8, 35}, {1.95, 39},
                                                  {2.05, 42}, {2.1, 43}, {2.4, 53}};
  for (auto scale : {ValidationScale::tiny, ValidationScale::quick, ValidationScale::paper}) {
    const auto plan = validation_plan(scale);
    for (const auto& study : plan.studies) {
      for (const auto& p : study.points) {
        const bool long_transient = scale != ValidationScale::tiny && study.name != "peers";
        EXPECT_EQ(p.options.skip_blocks, long_transient ? blocks_at_radius.at(p.axes.radius_cm) : 5)
            << p.label << " at " << to_string(scale);
      }
    }
  }
}

}  // namespace
}  // namespace siloflow::cli
