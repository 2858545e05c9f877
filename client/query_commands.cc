#include "client/query_commands.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "client/json_output.h"
#include "client/report_text.h"
#include "client/run_source.h"
#include "client/units.h"
#include "storage/run_columns.h"
#include "storage/run_store.h"

namespace siloflow::cli {
namespace {

// "30" is exactly 30; "1cm..2.5cm" is a closed range.
struct Range {
  double lo, hi;
};

template <typename Parse>
std::optional<Range> parse_filter(const std::string& text, const char* option, Parse parse) {
  if (text.empty()) return std::nullopt;
  const auto dots = text.find("..");
  if (dots == std::string::npos) {
    const double v = parse(text, option);
    return Range{v, v};
  }
  const std::string lo = text.substr(0, dots), hi = text.substr(dots + 2);
  if (lo.empty() || hi.empty()) {
    throw UsageError(std::string(option) + ": the range '" + text +
                     "' is missing an end (write LOW..HIGH, e.g. 1cm..2.5cm)");
  }
  const Range r{parse(lo, option), parse(hi, option)};
  if (r.lo > r.hi) {
    throw UsageError(std::string(option) + ": the range '" + text +
                     "' is inverted (its low end is above its high end)");
  }
  return r;
}

std::string fmt(bool has, double v, const char* format) {
  if (!has) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void apply_range(v1::Range* out, const std::optional<Range>& r) {
  out->set_lo(r->lo);
  out->set_hi(r->hi);
}

}  // namespace

void QueryOptions::add_filters(CLI::App& c) {
  c.add_option("--beta", beta, "Hopper angle in degrees, or a range 0..30")->group("Filters");
  c.add_option("--radius", radius, "Orifice radius, or a range 1cm..2.5cm (or 10d..25d)")
      ->group("Filters");
  c.add_option("--gap", gap, "Plate gap, or a range 1.05d..1.2d")->group("Filters");
  c.add_option("--wall-friction", wall_friction, "Bead-plate friction, or a range 0..0.4")
      ->group("Filters");
  c.add_option("--state", state, "How the run ended: measured, clogged, emptied, ...")
      ->group("Filters");
  c.add_option("--owner", owner, "Who ran it")->group("Filters");
  c.add_option("--diameter", diameter,
               "The bead diameter a length in d means here (default 0.1cm, the paper's)")
      ->group("Filters");
}

void QueryOptions::add_store(CLI::App& c) {
  c.add_flag("--local", local, "This machine's store (the runs of `siloflow run`)")->group("Store");
  c.add_option("--db", db, "The store file (default: the per-user store of `siloflow run`)")
      ->group("Store");
}

v1::QueryRunsRequest QueryOptions::resolve() const {
  const Length d = parse_length(diameter, "--diameter");
  if (d.in_diameters || !(d.value > 0.0)) {
    throw UsageError("--diameter: give a positive length such as 0.1cm or 1mm, got '" + diameter +
                     "'");
  }
  const double d_cm = d.value;
  auto radius_cm = [d_cm](const std::string& t, const char* o) {
    return parse_radius_cm(t, o, d_cm);
  };
  auto gap_over_d = [d_cm](const std::string& t, const char* o) {
    return parse_gap_over_d(t, o, d_cm);
  };
  v1::QueryRunsRequest q;
  if (auto r = parse_filter(beta, "--beta", parse_beta_deg)) {
    apply_range(q.mutable_hopper_angle_deg(), r);
  }
  if (auto r = parse_filter(radius, "--radius", radius_cm)) {
    apply_range(q.mutable_orifice_radius_cm(), r);
  }
  if (auto r = parse_filter(gap, "--gap", gap_over_d)) apply_range(q.mutable_gap_over_d(), r);
  if (auto r = parse_filter(wall_friction, "--wall-friction", parse_friction)) {
    apply_range(q.mutable_plate_friction(), r);
  }
  if (!state.empty()) q.set_state(state);
  if (!owner.empty()) q.set_owner(owner);
  return q;
}

std::string QueryOptions::store_path() const {
  return db.empty() ? storage::default_store_path() : db;
}

int runs_command(RunSource& source, const QueryOptions& o) {
  const auto runs = source.runs(o.resolve());
  print_runs(runs, o);
  if (runs.empty() && !o.json && !o.csv) {
    std::fprintf(stderr, "no runs match in %s\n", source.where().c_str());
  }
  return 0;
}

void print_runs(const std::vector<v1::RunSummary>& unsorted, const QueryOptions& o) {
  using Row = v1::RunSummary;
  static const std::map<std::string, double (*)(const Row&)> keys = {
      {"id", [](const Row& r) { return static_cast<double>(r.run_id()); }},
      {"beta", [](const Row& r) { return r.hopper_angle_deg(); }},
      {"R", [](const Row& r) { return r.orifice_radius_cm(); }},
      {"gap", [](const Row& r) { return r.gap_over_d(); }},
      {"mu_w", [](const Row& r) { return r.plate_friction(); }},
      {"Q",
       [](const Row& r) {
         return r.has_flow_rate_mean_beads_per_s() ? r.flow_rate_mean_beads_per_s() : -1.0;
       }},
  };
  const auto key = keys.find(o.sort);
  if (key == keys.end()) {
    throw UsageError("--sort: '" + o.sort + "' is not a column (id, beta, R, gap, mu_w, Q)");
  }
  std::vector<Row> runs = unsorted;
  std::stable_sort(runs.begin(), runs.end(),
                   [&](const auto& a, const auto& b) { return key->second(a) < key->second(b); });
  if (o.json) {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& r : runs) out.push_back(row_json(r));
    std::cout << out.dump(2) << "\n";
    return;
  }
  if (o.csv) {
    std::string header;
    for (const auto* c : storage::run_columns()) header += (header.empty() ? "" : ",") + c->name();
    std::cout << header << "\n";
    for (const auto& r : runs) {
      std::string line;
      for (const auto* c : storage::run_columns()) {
        line += (line.empty() ? "" : ",") + storage::column_text(r, c);
      }
      std::cout << line << "\n";
    }
    return;
  }
  // What tells two runs at the same (β, R, ε, μ_w) apart: the silo's width, the beads, the seed.
  std::printf("%5s %5s %6s %5s %5s %5s %7s %6s %16s %6s %6s %5s %6s  %s\n", "id", "beta", "R",
              "gap", "mu_w", "W", "beads", "seed", "Q (beads/s)", "a", "b", "phi_c", "v_c",
              "state");
  std::printf("%5s %5s %6s %5s %5s %5s %7s %6s %16s %6s %6s %5s %6s\n", "", "deg", "cm", "d", "",
              "cm", "", "", "mean +- std", "", "", "", "cm/s");
  for (const auto& r : runs) {
    const std::string q =
        r.has_flow_rate_mean_beads_per_s()
            ? fmt(true, r.flow_rate_mean_beads_per_s(), "%.0f") + " +- " +
                  fmt(r.has_flow_rate_std_beads_per_s(), r.flow_rate_std_beads_per_s(), "%.0f")
            : "-";
    std::printf(
        "%5lld %5.1f %6.3f %5.3f %5.3f %5.1f %7lld %6llu %16s %6s %6s %5s %6s  %s\n",
        static_cast<long long>(r.run_id()), r.hopper_angle_deg(), r.orifice_radius_cm(),
        r.gap_over_d(), r.plate_friction(), r.width_cm(), static_cast<long long>(r.bead_count()),
        static_cast<unsigned long long>(r.seed()), q.c_str(), fmt(r.has_a(), r.a(), "%.3f").c_str(),
        fmt(r.has_b(), r.b(), "%.3f").c_str(), fmt(r.has_phi_c(), r.phi_c(), "%.3f").c_str(),
        fmt(r.has_v_c_cm_s(), r.v_c_cm_s(), "%.1f").c_str(), r.state().c_str());
  }
}

int show_command(RunSource& source, std::int64_t id, bool json) {
  const auto run = source.run(id);
  if (!run) {
    std::fprintf(stderr, "siloflow show: no run %lld in %s\n", static_cast<long long>(id),
                 source.where().c_str());
    return 1;
  }
  if (json) {
    nlohmann::ordered_json out = message_json(*run);
    out["summary"] = row_json(run->summary());  // the row with the store's columns, nulls kept
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const auto& r = run->summary();
  std::printf("run %lld  (%s, %s, by %s, job key %s)\n", static_cast<long long>(r.run_id()),
              r.state().c_str(), r.created_at().c_str(), r.owner().c_str(), r.job_key().c_str());
  std::cout << run_report_text(run->report());
  return 0;
}

}  // namespace siloflow::cli
