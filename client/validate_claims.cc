#include "client/validate_claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "core/measure/fluctuations.h"
#include "wire/cross_run_analysis.h"
#include "wire/run_report.h"

namespace siloflow::cli {
namespace {

// A value and its standard error (1σ).
struct Measure {
  double value, error;
};

// "value ± error", both in `format` (an error without its sign).
std::string text(const Measure& m, const char* format = "%.4g") {
  char v[32], e[32];
  std::snprintf(v, sizeof v, format, m.value);
  std::snprintf(e, sizeof e, format, m.error);
  return std::string(v) + " ± " + (e[0] == '+' ? e + 1 : e);
}

std::string number(double v, const char* format = "%.4g") {
  char out[32];
  std::snprintf(out, sizeof out, format, v);
  return out;
}

std::optional<Measure> flow_rate(const v1::RunResult* r) {
  if (!r || !r->summary().has_flow_rate_mean_beads_per_s() ||
      !r->summary().has_flow_rate_sem_beads_per_s()) {
    return std::nullopt;
  }
  return Measure{r->summary().flow_rate_mean_beads_per_s(),
                 r->summary().flow_rate_sem_beads_per_s()};
}

Measure difference(const Measure& a, const Measure& b) {
  return {a.value - b.value, std::hypot(a.error, b.error)};
}

// Q at a point of a sweep over its runs, one per seed: the mean of their means (each measured
// over the same number of blocks) with its standard error √(Σ sem²)/k.
struct PooledRate {
  Measure q;
  int seeds;
};

std::optional<PooledRate> flow_rate_at(const std::vector<v1::RunResult>& runs,
                                       const SweepPoint& at) {
  double sum = 0, variance = 0;
  int k = 0;
  for (const auto& r : runs) {
    const auto q = flow_rate(&r);
    if (!q || !same_point(axes_of(r.summary()), at)) continue;
    sum += q->value, variance += q->error * q->error, ++k;
  }
  if (k == 0) return std::nullopt;
  return PooledRate{{sum / k, std::sqrt(variance) / k}, k};
}

// a − b in `unit`, and how many seeds went into each side when more than one.
std::string difference_text(const PooledRate& a, const PooledRate& b, const char* unit = "") {
  std::string seeds;
  if (a.seeds > 1 || b.seeds > 1) {
    seeds = a.seeds == b.seeds
                ? " (" + std::to_string(a.seeds) + " seeds each)"
                : " (" + std::to_string(a.seeds) + " and " + std::to_string(b.seeds) + " seeds)";
  }
  return text(difference(a.q, b.q), "%+.0f") + unit + seeds;
}

// A difference or a slope whose sign is the claim: resolved when it is more than 2σ from zero.
Verdict by_sign(const Measure& m, int expected_sign) {
  if (!std::isfinite(m.error) || std::abs(m.value) <= 2 * m.error) return Verdict::not_resolved;
  return (m.value > 0) == (expected_sign > 0) ? Verdict::pass : Verdict::fail;
}

// Every part must pass; one that fails fails the claim, one not run leaves it not run.
Verdict combined(const std::vector<Verdict>& parts) {
  if (parts.empty()) return Verdict::not_run;
  for (Verdict worst : {Verdict::fail, Verdict::not_run, Verdict::not_resolved}) {
    if (std::find(parts.begin(), parts.end(), worst) != parts.end()) return worst;
  }
  return Verdict::pass;
}

// The weighted least-squares slope of y(x), weights 1/σ², with its standard error.
Measure weighted_slope(const std::vector<double>& x, const std::vector<Measure>& y) {
  double sw = 0, sx = 0, sy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1 / (y[i].error * y[i].error);
    sw += w, sx += w * x[i], sy += w * y[i].value;
  }
  const double mx = sx / sw, my = sy / sw;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1 / (y[i].error * y[i].error);
    sxx += w * (x[i] - mx) * (x[i] - mx), sxy += w * (x[i] - mx) * (y[i].value - my);
  }
  return {sxy / sxx, 1 / std::sqrt(sxx)};
}

// n of Q ∝ R^n: least squares on log Q against log R, the error from the residuals.
Measure power_law_exponent(const std::vector<double>& r, const std::vector<double>& q) {
  const std::size_t n = r.size();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += std::log(r[i]) / n, my += std::log(q[i]) / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (std::log(r[i]) - mx) * (std::log(r[i]) - mx);
    sxy += (std::log(r[i]) - mx) * (std::log(q[i]) - my);
  }
  const double slope = sxy / sxx;
  double rss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = std::log(q[i]) - my - slope * (std::log(r[i]) - mx);
    rss += e * e;
  }
  return {slope, n > 2 ? std::sqrt(rss / (n - 2) / sxx) : NAN};
}

const v1::FitGroup* fit_group(const v1::FitResponse& fits, double beta) {
  for (const auto& g : fits.groups()) {
    if (same_parameter(g.hopper_angle_deg(), beta)) return &g;
  }
  return nullptr;
}

ClaimResult pearson(const ValidationData& d) {
  const auto fits = d.fits("fig2b");
  std::string value;
  std::vector<Verdict> parts;
  for (double beta : {0.0, 30.0}) {
    const auto* g = fit_group(fits, beta);
    const bool fitted = g && law_is_fitted(*g);
    value += (value.empty() ? "" : "; ") + std::string("β = ") + number(beta) + "°: " +
             (fitted ? "r = " + number(g->pearson_r(), "%.4f")
                     : "no fit (it needs γ, φ_∞ and 3 radii or more)");
    parts.push_back(!fitted                 ? Verdict::not_run
                    : g->pearson_r() > 0.99 ? Verdict::pass
                                            : Verdict::fail);
  }
  return {value, combined(parts)};
}

// The distinct points at hopper angle β of a study's runs, whatever their seeds, by radius.
std::vector<SweepPoint> points_at_angle(const std::vector<v1::RunResult>& runs, double beta) {
  std::vector<SweepPoint> out;
  for (const auto& r : runs) {
    const SweepPoint p = axes_of(r.summary());
    if (same_parameter(p.beta_deg, beta) && !contains_point(out, p)) out.push_back(p);
  }
  std::sort(out.begin(), out.end(),
            [](const SweepPoint& a, const SweepPoint& b) { return a.radius_cm < b.radius_cm; });
  return out;
}

// n of the flat silo's Q ∝ R^n, each radius's Q pooled over its seeds.
ClaimResult exponent(const ValidationData& d) {
  const auto& runs = d.study("fig2b");
  std::vector<double> r, q;
  for (const SweepPoint& p : points_at_angle(runs, 0)) {
    if (const auto pooled = flow_rate_at(runs, p)) {
      r.push_back(p.radius_cm), q.push_back(pooled->q.value);
    }
  }
  if (r.size() < 2) return {"fewer than two flat-silo runs with a flow rate", Verdict::not_run};
  const Measure n = power_law_exponent(r, q);
  if (!std::isfinite(n.error))
    return {"n = " + number(n.value) + " (2 points: no error)", Verdict::not_resolved};
  const Verdict v = std::abs(n.value - 1.5) <= 0.2 ? Verdict::pass : Verdict::fail;
  return {"n = " + text(n, "%.3f") + " over " + std::to_string(r.size()) + " radii", v};
}

// The distinct values of one axis over a study's runs, in order.
std::vector<double> axis(const std::vector<v1::RunResult>& runs, double SweepPoint::*of) {
  std::vector<double> out;
  for (const auto& r : runs) {
    const double v = axes_of(r.summary()).*of;
    if (std::none_of(out.begin(), out.end(), [&](double o) { return same_parameter(o, v); }))
      out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Q(β) against Q(0°) at every radius of the flat silo's runs.
ClaimResult against_flat(const ValidationData& d, double beta, int expected_sign) {
  const auto& runs = d.study("fig2b");
  ClaimResult out{"", Verdict::not_run};
  std::vector<Verdict> parts;
  for (const SweepPoint& flat_at : points_at_angle(runs, 0)) {
    SweepPoint other_at = flat_at;
    other_at.beta_deg = beta;
    const auto flat = flow_rate_at(runs, flat_at), other = flow_rate_at(runs, other_at);
    if (!flat || !other) {
      parts.push_back(Verdict::not_run);
      continue;
    }
    parts.push_back(by_sign(difference(other->q, flat->q), expected_sign));
    if (parts.back() == Verdict::not_resolved)
      out.to_repeat.insert(out.to_repeat.end(), {flat_at, other_at});
    out.value += (out.value.empty() ? "" : "; ") + std::string("R = ") + number(flat_at.radius_cm) +
                 " cm: " + difference_text(*other, *flat);
  }
  out.value =
      out.value.empty() ? "no pair of runs" : "Q(" + number(beta) + "°) − Q(0°) = " + out.value;
  out.verdict = combined(parts);
  return out;
}

ClaimResult within(const std::optional<v1::FitValue>& v, double target, double tolerance,
                   const char* name) {
  if (!v) return {std::string("no fit of ") + name, Verdict::not_run};
  const Measure m{v->value(), v->error()};
  const std::string value = std::string(name) + " = " + text(m, "%.3f");
  if (m.error > tolerance) return {value, Verdict::not_resolved};
  return {value, std::abs(m.value - target) <= tolerance ? Verdict::pass : Verdict::fail};
}

std::optional<v1::FitValue> hopper_fit(const ValidationData& d, bool gamma) {
  const auto fits = d.fits("fig2b");
  const auto* g = fit_group(fits, 30);
  if (!g) return std::nullopt;
  if (gamma) return g->has_gamma() ? std::optional(g->gamma()) : std::nullopt;
  return g->has_phi_inf() ? std::optional(g->phi_inf()) : std::nullopt;
}

const v1::Fluctuations* fluctuations(const ValidationData& d) {
  const auto& runs = d.study("fig6");
  if (runs.empty() || !runs[0].report().has_fluctuations()) return nullptr;
  const auto& f = runs[0].report().fluctuations();
  return f.error().empty() && f.samples() > 0 ? &f : nullptr;
}

// The fluctuations of a run tested bin by bin in x (measure::normality_within_bins): what the
// pooled test's verdict does not tell apart, a non-normal δv from a normal one whose spread
// changes across the orifice.
std::string normality_within_bins_text(const v1::RunResult& run) {
  const auto n = measure::normality_within_bins(wire::velocity_deviations(run),
                                                run.report().profiles().vx_cm_s_size());
  if (n.bins_tested == 0) return "";
  return "; within each of " + std::to_string(n.bins_tested) +
         " bins of x/R (≥ 20 crossings) p > 0.05 in " + std::to_string(n.bins_normal_dvx) +
         " (δv_x) and " + std::to_string(n.bins_normal_dvz) +
         " (δv_z), of Gaussians ≈ 95 % expected";
}

ClaimResult gaussian(const ValidationData& d) {
  const auto* f = fluctuations(d);
  if (!f) return {"no fluctuation statistics", Verdict::not_run};
  const double px = f->shapiro_wilk_dvx().p(), pz = f->shapiro_wilk_dvz().p();
  // The verdict is the pooled test's, the paper's protocol; the bins' count is said beside it.
  return {"pooled Shapiro–Wilk p = " + number(px, "%.3g") + " (δv_x), " + number(pz, "%.3g") +
              " (δv_z), n = " + std::to_string(f->samples()) +
              normality_within_bins_text(d.study("fig6")[0]),
          px > 0.05 && pz > 0.05 ? Verdict::pass : Verdict::fail};
}

// Uncorrelated as an effect size: |r| < kWeakCorrelation, δv_x accounting for under 1 % of δv_z's
// variance. Not "r = 0 within 2/√n": that takes the crossings as independent, and a run's r spreads
// by some 0.044 between seeds at the fig6 point (docs/validation.md), over twice 1/√n, as its
// crossings come in clusters and its packing stays lopsided one way or the other for the whole
// run. The run's own spread, a jackknife over its flow-rate blocks, is said beside (the spread
// between seeds, which one run cannot measure, is the larger).
constexpr double kWeakCorrelation = 0.1;

ClaimResult uncorrelated(const ValidationData& d) {
  const auto* f = fluctuations(d);
  if (!f) return {"no fluctuation statistics", Verdict::not_run};
  const auto& run = d.study("fig6")[0];
  const auto deviations = wire::velocity_deviations(run);
  const int blocks = run.report().flow_rate().blocks_size();
  const auto r = measure::correlation_over_blocks(deviations, blocks);
  if (!r) return {"fewer than 2 blocks of crossings", Verdict::not_run};
  const double iid = 1 / std::sqrt(static_cast<double>(f->samples()));
  const std::string value = "r = " + number(f->correlation(), "%+.3f") + " ± " +
                            number(r->standard_error, "%.3f") + " (jackknife over the " +
                            std::to_string(blocks) + " blocks; as independent crossings ± " +
                            number(iid, "%.3f") + ")";
  return {value, std::abs(f->correlation()) < kWeakCorrelation ? Verdict::pass : Verdict::fail};
}

ClaimResult larger_at_edges(const ValidationData& d) {
  const auto* f = fluctuations(d);
  if (!f || f->x_over_r_size() == 0) return {"no fluctuation profile", Verdict::not_run};
  double edge = 0, centre = 0;
  int ne = 0, nc = 0;
  for (int i = 0; i < f->x_over_r_size(); ++i) {
    const double s = f->std_dvz_cm_s_by_x(i);
    if (!std::isfinite(s) || s <= 0) continue;
    (std::abs(f->x_over_r(i)) >= 0.5 ? (edge += s, ++ne) : (centre += s, ++nc));
  }
  if (!ne || !nc) return {"too few bins with samples", Verdict::not_run};
  edge /= ne, centre /= nc;
  return {"σ(δv_z) " + number(edge, "%.3g") + " cm/s at |x/R| ≥ 0.5, " + number(centre, "%.3g") +
              " cm/s inside",
          edge > centre ? Verdict::pass : Verdict::fail};
}

ClaimResult friction_lowers_q(const ValidationData& d) {
  const auto& runs = d.study("fig7");
  const auto mus = axis(runs, &SweepPoint::plate_friction);
  if (mus.size() < 2) return {"fewer than two frictions", Verdict::not_run};
  const double radius = runs.front().summary().orifice_radius_cm();
  ClaimResult out{"", Verdict::not_run};
  std::vector<Verdict> parts;
  for (double gap : axis(runs, &SweepPoint::gap_over_d)) {
    const SweepPoint high_at{0, radius, gap, mus.back()}, none_at{0, radius, gap, mus.front()};
    const auto high = flow_rate_at(runs, high_at), none = flow_rate_at(runs, none_at);
    if (!high || !none) {
      parts.push_back(Verdict::not_run);
      continue;
    }
    parts.push_back(by_sign(difference(high->q, none->q), -1));
    if (parts.back() == Verdict::not_resolved)
      out.to_repeat.insert(out.to_repeat.end(), {high_at, none_at});
    out.value += (out.value.empty() ? "" : "; ") + std::string("ε = ") + number(gap, "%.2f") +
                 " d: " + difference_text(*high, *none);
  }
  out.value = "Q(μ_w = " + number(mus.back()) + ") − Q(0) = " + out.value;
  out.verdict = combined(parts);
  return out;
}

// The range of Q over ε at each μ_w, against the fall of Q from the lowest μ_w to the highest.
ClaimResult gap_matters_little(const ValidationData& d) {
  const auto& runs = d.study("fig7");
  if (runs.empty()) return {"no pair of frictions", Verdict::not_run};
  const auto mus = axis(runs, &SweepPoint::plate_friction),
             gaps = axis(runs, &SweepPoint::gap_over_d);
  const double radius = runs.front().summary().orifice_radius_cm();
  double widest_over_gap = 0, smallest_over_mu = INFINITY;
  for (double mu : mus) {
    double lo = INFINITY, hi = -INFINITY;
    for (double gap : gaps) {
      if (const auto q = flow_rate_at(runs, {0, radius, gap, mu})) {
        lo = std::min(lo, q->q.value), hi = std::max(hi, q->q.value);
      }
    }
    if (hi > lo) widest_over_gap = std::max(widest_over_gap, hi - lo);
  }
  for (double gap : gaps) {
    const auto none = flow_rate_at(runs, {0, radius, gap, mus.front()});
    const auto high = flow_rate_at(runs, {0, radius, gap, mus.back()});
    if (none && high) smallest_over_mu = std::min(smallest_over_mu, none->q.value - high->q.value);
  }
  if (!std::isfinite(smallest_over_mu)) return {"no pair of frictions", Verdict::not_run};
  return {"Q over ε at fixed μ_w spans at most " + number(widest_over_gap, "%.0f") +
              " beads/s; over μ_w at fixed ε at least " + number(smallest_over_mu, "%.0f"),
          widest_over_gap < 0.5 * smallest_over_mu ? Verdict::pass : Verdict::fail};
}

// dQ/dε at each μ_w of the class, its sign the claim's. Each run is a sample of Q at its ε, so
// the runs of further seeds enter the line as they are.
ClaimResult gap_trend(const ValidationData& d, double mu_lo, double mu_hi, int expected_sign) {
  const auto& runs = d.study("fig7");
  ClaimResult out{"", Verdict::not_run};
  std::vector<Verdict> parts;
  for (double mu : axis(runs, &SweepPoint::plate_friction)) {
    if (mu < mu_lo - 1e-9 || mu > mu_hi + 1e-9) continue;
    std::vector<double> x;
    std::vector<Measure> y;
    std::vector<SweepPoint> points;
    for (const auto& r : runs) {
      const auto q = flow_rate(&r);
      if (same_parameter(r.summary().plate_friction(), mu) && q && q->error > 0) {
        x.push_back(r.summary().gap_over_d()), y.push_back(*q);
        points.push_back(axes_of(r.summary()));
      }
    }
    if (x.size() < 2) {
      parts.push_back(Verdict::not_run);
      continue;
    }
    const Measure slope = weighted_slope(x, y);
    parts.push_back(by_sign(slope, expected_sign));
    if (parts.back() == Verdict::not_resolved)
      out.to_repeat.insert(out.to_repeat.end(), points.begin(), points.end());
    out.value += (out.value.empty() ? "" : "; ") + std::string("μ_w = ") + number(mu) + ": " +
                 text(slope, "%+.0f") + " beads/s per d over " + std::to_string(x.size()) + " runs";
  }
  out.value = out.value.empty() ? "no friction of this class was run" : "dQ/dε at " + out.value;
  out.verdict = combined(parts);
  return out;
}

ClaimResult naive_overestimates(const ValidationData& d) {
  const auto& runs = d.study("naive2d");
  if (runs.size() < 2) return {"the two runs are missing", Verdict::not_run};
  const double r = runs.front().summary().orifice_radius_cm();
  const SweepPoint naive_at{0, r, 1.0, 0.0}, real_at{0, r, 1.10, 0.23};
  const auto naive = flow_rate_at(runs, naive_at), real = flow_rate_at(runs, real_at);
  if (!naive || !real) return {"a run has no flow rate", Verdict::not_run};
  ClaimResult out{"Q(ε = d, μ_w = 0) − Q(ε = 1.10 d, μ_w = 0.23) = " +
                      difference_text(*naive, *real, " beads/s"),
                  by_sign(difference(naive->q, real->q), +1)};
  if (out.verdict == Verdict::not_resolved) out.to_repeat = {naive_at, real_at};
  return out;
}

// The peers' Q on the standard case (LAMMPS and LIGGGHTS, docs/validation.md).
ClaimResult against_peers(const ValidationData& d) {
  const auto& runs = d.study("peers");
  const auto q = runs.empty() ? std::nullopt : flow_rate(&runs.front());
  if (!q) return {"no run of the standard case", Verdict::not_run};
  std::vector<Verdict> parts;
  std::string value = "Q = " + text(*q, "%.0f");
  for (const auto& [name, peer] :
       {std::pair{"LAMMPS", Measure{6996, 100}}, {"LIGGGHTS", Measure{6984, 115}}}) {
    const Measure diff = difference(*q, peer);
    value += std::string("; − ") + name + " = " + text(diff, "%+.0f");
    parts.push_back(std::abs(diff.value) <= 2 * diff.error ? Verdict::pass : Verdict::fail);
  }
  return {value, combined(parts)};
}

// Each hopper angle of the width study at W and at 2 W: a hopper narrowed with its silo is
// truncated (its walls meet the side walls (W/2 − R) tan β above the orifice), so a flat point
// alone would not show the rule holds for the hoppers.
ClaimResult width_leaves_q(const ValidationData& d) {
  std::map<double, std::vector<const v1::RunResult*>> by_angle;
  for (const auto& r : d.study("width")) by_angle[r.summary().hopper_angle_deg()].push_back(&r);
  std::vector<Verdict> parts;
  std::string value;
  for (auto& [beta, runs] : by_angle) {
    if (runs.size() < 2) continue;
    std::sort(runs.begin(), runs.end(), [](const v1::RunResult* a, const v1::RunResult* b) {
      return a->summary().width_cm() < b->summary().width_cm();
    });
    const auto narrow = flow_rate(runs.front()), wide = flow_rate(runs.back());
    if (!narrow || !wide) continue;
    const Measure diff = difference(*wide, *narrow);
    value += (value.empty() ? "" : "; ") + std::string("β = ") + number(beta) +
             "°: Q(2 W) − Q(W) = " + text(diff, "%+.0f") + " beads/s";
    parts.push_back(std::abs(diff.value) <= 2 * diff.error ? Verdict::pass : Verdict::fail);
  }
  if (parts.empty()) {
    return {"no angle has runs at both widths", Verdict::not_run};
  }
  return {value, combined(parts)};
}

}  // namespace

SweepPoint axes_of(const v1::RunSummary& s) {
  return {s.hopper_angle_deg(), s.orifice_radius_cm(), s.gap_over_d(), s.plate_friction()};
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::pass:
      return "pass";
    case Verdict::fail:
      return "fail";
    case Verdict::not_resolved:
      return "not resolved";
    case Verdict::not_run:
      break;
  }
  return "not run";
}

std::vector<v1::RunResult> ValidationData::first_seed(const std::string& name) const {
  std::vector<v1::RunResult> out;
  for (const auto& r : study(name)) {
    const auto& s = r.summary();
    const bool seen = std::any_of(out.begin(), out.end(), [&](const v1::RunResult& o) {
      return same_point(axes_of(o.summary()), axes_of(s)) &&
             same_parameter(o.summary().width_cm(), s.width_cm());
    });
    if (!seen) out.push_back(r);
  }
  return out;
}

v1::FitResponse ValidationData::fits(const std::string& name) const {
  std::vector<v1::RunSummary> rows;
  for (const auto& r : first_seed(name)) rows.push_back(r.summary());
  return wire::fit_runs(rows);
}

bool law_is_fitted(const v1::FitGroup& g) {
  return g.has_gamma() && g.has_phi_inf() && g.runs_size() >= 3;
}

const std::vector<v1::RunResult>& ValidationData::study(const std::string& name) const {
  static const std::vector<v1::RunResult> none;
  const auto it = runs.find(name);
  return it == runs.end() ? none : it->second;
}

const std::vector<Claim>& validation_claims() {
  static const std::vector<Claim> claims = {
      {"fig2b.pearson", "fig2b", "Q(R) follows Eq. 6 for β = 0° and 30° (Pearson r > 0.99)",
       "r of measured against Eq. 6 (the cross-run fit) above 0.99 for each β, as the paper",
       pearson},
      {"fig2b.exponent", "fig2b", "flat silo: Q ∝ D^{3/2} (2-D Beverloo)",
       "n of Q ∝ R^n within 0.2 of 3/2: fitted on R itself, Beverloo's (R − k d/2)^{3/2} raises "
       "the bare exponent by up to 0.15 over R ≥ 6 d",
       exponent},
      {"fig2b.hopper_slower", "fig2b", "the β = 30° hopper discharges slower than the flat silo",
       "Q(30°) < Q(0°) at every R, each difference resolved at 2σ (the combined s.e.m.)",
       [](const ValidationData& d) { return against_flat(d, 30, -1); }},
      {"fig2b.steep_hopper", "fig2b", "Q depends on β non-monotonically: Q(60°) above Q(0°)",
       "Q(60°) > Q(0°) at every R, resolved at 2σ",
       [](const ValidationData& d) { return against_flat(d, 60, +1); }},
      {"fig5.gamma", "fig2b", "β = 30°: γ_num = 1.18 (experiment 0.98)",
       "γ within 10 % of 1.18; not resolved when its standard error is larger than that",
       [](const ValidationData& d) { return within(hopper_fit(d, true), 1.18, 0.118, "γ"); }},
      {"fig5.phi_inf", "fig2b", "β = 30°: φ_∞,num = 0.77 (experiment 0.84)",
       "φ_∞ within 0.03 of 0.77: under half the paper's gap to experiment (0.07), so that a "
       "pass cannot be the experiment's value",
       [](const ValidationData& d) { return within(hopper_fit(d, false), 0.77, 0.03, "φ_∞"); }},
      {"fig6.gaussian", "fig6", "δv_x and δv_z pass Shapiro–Wilk at p = 0.05",
       "p > 0.05 for both components, as the paper's test", gaussian},
      {"fig6.uncorrelated", "fig6", "δv_x and δv_z are uncorrelated",
       "|r| < 0.1: under 1 % of the variance shared, over twice the spread of a run's r between "
       "seeds (some 0.044)",
       uncorrelated},
      {"fig6.edges", "fig6", "the fluctuations are larger at the orifice's edges",
       "mean σ(δv_z) over |x/R| ≥ 0.5 above its mean inside", larger_at_edges},
      {"fig7.friction", "fig7", "μ_w lowers Q strongly",
       "Q at the highest μ_w below Q at μ_w = 0 for every ε, resolved at 2σ", friction_lowers_q},
      {"fig7.gap", "fig7", "ε matters little next to μ_w",
       "the largest range of Q over ε (at one μ_w) under half the smallest fall over μ_w (at one "
       "ε)",
       gap_matters_little},
      {"fig8.mu0", "fig7", "at μ_w = 0, Q rises slightly with ε",
       "dQ/dε > 0 at μ_w = 0, resolved at 2σ (weighted least squares over ε)",
       [](const ValidationData& d) { return gap_trend(d, 0.0, 0.0, +1); }},
      {"fig8.moderate", "fig7", "at moderate μ_w (0.2–0.4), Q falls with ε",
       "dQ/dε < 0 at each μ_w in [0.2, 0.4], resolved at 2σ",
       [](const ValidationData& d) { return gap_trend(d, 0.2, 0.4, -1); }},
      {"fig8.high", "fig7", "at μ_w ≥ 0.6, Q rises with ε again",
       "dQ/dε > 0 at each μ_w ≥ 0.6, resolved at 2σ",
       [](const ValidationData& d) { return gap_trend(d, 0.6, 1.0, +1); }},
      {"naive2d", "naive2d", "the naive 2-D limit (ε = d, μ_w = 0) clearly overestimates Q",
       "Q(ε = d, μ_w = 0) above Q(ε = 1.10 d, μ_w = 0.23), resolved at 2σ", naive_overestimates},
      {"peers", "peers", "LAMMPS 6996 ± 100 and LIGGGHTS 6984 ± 115 beads/s on the standard case",
       "siloflow's Q within 2σ (the combined s.e.m.) of each", against_peers},
      {"width", "width", "(quick scale) the narrower silo leaves Q unaffected",
       "Q at 2 W within 2σ of Q at W, for the flat silo and for β = 30°", width_leaves_q},
  };
  return claims;
}

}  // namespace siloflow::cli
