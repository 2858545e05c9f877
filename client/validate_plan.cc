#include "client/validate_plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "client/units.h"

namespace siloflow::cli {
namespace {

constexpr double kBeadDiameterCm = 0.1;
// The paper does not list its orifice radii; these span its figures' range (R = 0.5 to 2.5 cm),
// and 1.95 cm (Fig. 6) and 2.05 cm (Figs. 7 and 8) are its named points.
const std::vector<double> kRadiiCm = {0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4};
const std::vector<double> kGapsOverD = {1.05, 1.10, 1.15, 1.20, 1.30};
const std::vector<double> kPlateFrictions = {0.0, 0.2, 0.4, 0.6, 0.8};

std::string number(double v, const char* unit = "") {
  char text[48];
  std::snprintf(text, sizeof text, "%g%s", v, unit);
  return text;
}

// The transient the quick and paper points skip before their blocks (docs/validation.md,
// "Transient"): about 0.15 s of flow. The first quick validation skipped the default 5 blocks and
// found the flow through R > 1.2 cm still speeding up during its blocks (its second half against
// its first: +5 % at R = 1.5 cm, +8 to +19 % at 2.1 and 2.4 cm). Runs with no block skipped became
// steady about 0.1 s after the opening at R = 2.05 cm (W = 10.5 cm) and 0.12 s after it at
// R = 1.2 cm (W = 12 and 24 cm), and some then drifted by a few per cent over the next 0.3 s as
// reinjected beads replaced the lattice. A transient of one duration keeps every point's blocks
// at the same age of the flow, early as the paper's (64 blocks in under a second). In blocks it
// takes Q from R^{3/2} and the flat silo's 9900 beads/s at R = 1.2 cm: 7 blocks at R = 0.6 cm,
// 53 at 2.4 cm.
constexpr double kTransientS = 0.15;
constexpr double kReferenceRadiusCm = 1.2;
constexpr double kReferenceFlowRateBeadsPerS = 9900;  // flat, at kReferenceRadiusCm

int transient_blocks(double radius_cm, int beads_per_block) {
  const double q_estimate_beads_per_s =
      kReferenceFlowRateBeadsPerS * std::pow(radius_cm / kReferenceRadiusCm, 1.5);
  return std::max(
      5, static_cast<int>(std::ceil(kTransientS * q_estimate_beads_per_s / beads_per_block)));
}

// The silo of a scale around one point: `base` is the scale's run, sized here when the width
// follows R (quick).
class PointMaker {
 public:
  PointMaker(ValidationScale scale, RunOptions base) : scale_(scale), base_(std::move(base)) {}
  ValidationPoint operator()(const SweepPoint& a, double width_factor = 1.0) const {
    RunOptions o = base_;
    o.beta = number(a.beta_deg);
    o.radius = number(a.radius_cm, "cm");
    o.gap = number(a.gap_over_d, "d");
    o.wall_friction = number(a.plate_friction);
    std::string extra;
    if (scale_ != ValidationScale::tiny) {
      o.skip_blocks = transient_blocks(a.radius_cm, o.block_size);
    }
    if (scale_ == ValidationScale::quick) {
      // Twice the narrowest silo of Mankoc et al. (2007), W > 2.5 D and W > D + 30 d (rounded
      // up to 0.5 cm): at that width itself Q came out 9 % low at R = 1.2 cm (flat; 5 % at
      // β = 30°) against twice it (docs/validation.md, "Width"). Filled to half its width (at
      // least 6 cm) and reinjected, so the head stays above the orifice for the whole
      // measurement. The paper's own bed is 0.68 W deep (1.2 x 10^5 beads in 40 cm); at
      // W = 12 cm and R = 1.2 cm a bed of W/2 gave the Q of one of W.
      const double d_cm = 2 * a.radius_cm;
      const double narrowest = std::ceil(2 * std::max(2.5 * d_cm, d_cm + 30 * kBeadDiameterCm)) / 2;
      const double w = width_factor * 2 * narrowest;
      const double height = std::max(w / 2, 6.0);
      // A hexagonal monolayer holds one bead per (√3/2) d²; 95 % of it, for the lattice's edges.
      o.beads = static_cast<std::int64_t>(0.95 * w * height /
                                          (std::sqrt(3.0) / 2 * kBeadDiameterCm * kBeadDiameterCm));
      o.width = number(w, "cm");
      if (width_factor != 1.0) extra = ", W = " + number(w, " cm");
    }
    return {o, point_label(a) + extra, a};
  }

 private:
  ValidationScale scale_;
  RunOptions base_;
};

RunOptions scale_base(ValidationScale scale) {
  RunOptions o;  // the paper's system: `siloflow run`'s defaults (W = 40 cm, 1.2 x 10^5 beads)
  if (scale == ValidationScale::tiny) {
    o.width = "3cm";
    o.beads = 500;
    o.reinject = true;
    o.blocks = 4;
    o.block_size = 20;
    o.settle_time = "0.05s";
  } else if (scale == ValidationScale::quick) {
    o.reinject = true;
    o.blocks = 32;
  }
  return o;
}

// The peers' standard case (LAMMPS and LIGGGHTS ran it: docs/validation.md): W = 10 cm, R = 1 cm,
// flat, 7979 beads, no reinjection, 5 blocks of 80 skipped, 64 measured.
ValidationPoint standard_case() {
  RunOptions o;
  o.width = "10cm";
  o.radius = "1cm";
  o.beta = "0";
  o.gap = "1.10d";
  o.wall_friction = "0.23";
  o.beads = 7979;
  return {o, "the standard case: W = 10 cm, R = 1 cm, β = 0°, 7979 beads", {0, 1, 1.10, 0.23}};
}

}  // namespace

std::string point_label(const SweepPoint& a) {
  char text[128];
  std::snprintf(text, sizeof text, "β = %g°, R = %g cm, ε = %.2f d, μ_w = %g", a.beta_deg,
                a.radius_cm, a.gap_over_d, a.plate_friction);
  return text;
}

bool same_parameter(double a, double b) {
  return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b));
}

bool same_point(const SweepPoint& a, const SweepPoint& b) {
  return same_parameter(a.beta_deg, b.beta_deg) && same_parameter(a.radius_cm, b.radius_cm) &&
         same_parameter(a.gap_over_d, b.gap_over_d) &&
         same_parameter(a.plate_friction, b.plate_friction);
}

bool contains_point(const std::vector<SweepPoint>& points, const SweepPoint& p) {
  return std::any_of(points.begin(), points.end(),
                     [&](const SweepPoint& q) { return same_point(p, q); });
}

std::vector<ValidationPoint> with_seed(const Study& study, const std::vector<SweepPoint>& points,
                                       std::uint64_t seed) {
  // Matched by the four axes alone: of a study with one point at two widths (width) both would
  // be repeated. No claim asks that of it.
  std::vector<ValidationPoint> out;
  for (const auto& p : study.points) {
    if (!contains_point(points, p.axes)) continue;
    ValidationPoint again = p;
    again.options.seed = seed;
    again.label += ", seed " + std::to_string(seed);
    out.push_back(again);
  }
  return out;
}

ValidationScale parse_validation_scale(const std::string& word) {
  if (word == "tiny") return ValidationScale::tiny;
  if (word == "quick") return ValidationScale::quick;
  if (word == "paper") return ValidationScale::paper;
  throw UsageError("--scale: '" + word + "' is not a scale (tiny, quick or paper)");
}

const char* to_string(ValidationScale scale) {
  switch (scale) {
    case ValidationScale::tiny:
      return "tiny";
    case ValidationScale::quick:
      return "quick";
    case ValidationScale::paper:
      break;
  }
  return "paper";
}

ValidationPlan validation_plan(ValidationScale scale) {
  const bool tiny = scale == ValidationScale::tiny;
  const PointMaker point(scale, scale_base(scale));
  const std::vector<double> radii = tiny ? std::vector<double>{0.4, 0.5} : kRadiiCm;
  const double fig6_radius = tiny ? 0.5 : 1.95;
  const double fig7_radius = tiny ? 0.5 : 2.05;
  // The quick scale's silos are twice as wide as first planned (PointMaker): it runs Figs. 7
  // and 8 at the three frictions whose profiles Fig. 8 shows, and three gaps, to stay within a
  // few hours. The paper scale runs the paper's grid.
  const bool quick = scale == ValidationScale::quick;
  const auto gaps = tiny    ? std::vector<double>{1.05, 1.20}
                    : quick ? std::vector<double>{1.05, 1.15, 1.30}
                            : kGapsOverD;
  const auto frictions = tiny || quick ? std::vector<double>{0.0, 0.4, 0.8} : kPlateFrictions;

  // Tiny repeats once, so that the pipeline's repeats are tested too. Quick does not, to stay
  // within a few hours on 2 cores: a round of the points of the Fig. 2b differences and the Fig. 8
  // slopes not resolved is some 17 runs, over an hour, and narrows each by √2 only
  // (`--max-seeds` asks for more). Paper repeats twice.
  const int max_seeds = tiny ? 2 : quick ? 1 : 3;
  ValidationPlan plan{scale, !tiny, "", {}, max_seeds};
  Study q_of_r{"fig2b", "Fig. 2b and 5: Q(R), v_c(R), φ_c(R), J_c(R) for β = 0°, 30°, 60°", {}};
  for (double beta : {0.0, 30.0, 60.0}) {
    for (double r : radii) q_of_r.points.push_back(point({beta, r, 1.10, 0.23}));
  }
  Study fluctuations{"fig6", "Fig. 6: velocity fluctuations, β = 30°", {}};
  fluctuations.points.push_back(point({30, fig6_radius, 1.10, 0.23}));
  Study confinement{"fig7", "Figs. 7 and 8: the flat silo over ε and μ_w", {}};
  for (double mu : frictions) {
    for (double gap : gaps) confinement.points.push_back(point({0, fig7_radius, gap, mu}));
  }
  Study naive{"naive2d", "The naive 2-D limit (ε = d, μ_w = 0) against ε = 1.10 d, μ_w = 0.23", {}};
  naive.points.push_back(point({0, fig7_radius, 1.0, 0.0}));
  naive.points.push_back(point({0, fig7_radius, 1.10, 0.23}));
  if (scale == ValidationScale::quick) {
    // A hopper too: narrowed with its silo, it is truncated (validate_claims.cc, width). First,
    // as it says whether the scale's silos are wide enough for the rest.
    Study width{
        "width", "The quick scale's silo width: a flat and a hopper point at W and 2 W", {}};
    for (double beta : {0.0, 30.0}) {
      width.points.push_back(point({beta, 1.2, 1.10, 0.23}));
      width.points.push_back(point({beta, 1.2, 1.10, 0.23}, 2.0));
    }
    plan.studies.push_back(width);
  }
  for (const Study& s : {q_of_r, fluctuations, confinement, naive}) plan.studies.push_back(s);
  if (!tiny) plan.studies.push_back({"peers", "The peers' standard case", {standard_case()}});

  switch (scale) {
    case ValidationScale::tiny:
      plan.note =
          "tiny: a 3 cm silo of 500 beads, reinjected, 4 blocks of 20 beads, R of 4 and 5 mm. "
          "It runs the whole pipeline in minutes; its verdicts say nothing of the physics.";
      break;
    case ValidationScale::quick:
      plan.note =
          "quick: the paper's physics in silos of twice the narrowest width of Mankoc et al. "
          "(2007), W = 2 max(2.5 D, D + 30 d), filled to W/2 (at least 6 cm) and reinjected; "
          "about 0.15 s of flow skipped (7 to 53 blocks of 80 beads), 32 blocks measured; Figs. 7 "
          "and 8 at μ_w ∈ {0, 0.4, 0.8} × ε ∈ {1.05, 1.15, 1.30} d; one seed (--max-seeds repeats "
          "the points of claims not resolved).";
      break;
    case ValidationScale::paper:
      plan.note =
          "paper: the paper's system, W = 40 cm and 1.2 x 10^5 beads; about 0.15 s of flow "
          "skipped (7 to 53 blocks of 80 beads), 64 blocks measured.";
      break;
  }
  return plan;
}

}  // namespace siloflow::cli
