#include "client/query_commands.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "client/units.h"

namespace siloflow::cli {
namespace {

// "30" is exactly 30; "1cm..2.5cm" is a closed range.
template <typename Parse>
std::optional<storage::Range> parse_filter(const std::string& text, const char* option,
                                           Parse parse) {
  if (text.empty()) return std::nullopt;
  const auto dots = text.find("..");
  if (dots == std::string::npos) return storage::Range::exactly(parse(text, option));
  const std::string lo = text.substr(0, dots), hi = text.substr(dots + 2);
  if (lo.empty() || hi.empty()) {
    throw UsageError(std::string(option) + ": the range '" + text +
                     "' is missing an end (write LOW..HIGH, e.g. 1cm..2.5cm)");
  }
  const storage::Range r{parse(lo, option), parse(hi, option)};
  if (r.lo > r.hi) {
    throw UsageError(std::string(option) + ": the range '" + text +
                     "' is inverted (its low end is above its high end)");
  }
  return r;
}

std::string fmt(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

nlohmann::ordered_json run_summary_json(const storage::RunRecord& r) {
  auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };
  return {{"id", r.id},
          {"job_key", r.job_key},
          {"created_at", r.created_at},
          {"owner", r.owner},
          {"state", r.state},
          {"beta_deg", r.beta_deg},
          {"orifice_radius_cm", r.orifice_radius_cm},
          {"gap_over_d", r.gap_over_d},
          {"wall_friction", r.wall_friction},
          {"width_cm", r.width_cm},
          {"bead_count", r.bead_count},
          {"seed", r.seed},
          {"engine_version", r.engine_version},
          {"flow_rate_beads_per_s", opt(r.flow_rate_beads_per_s)},
          {"flow_rate_std_beads_per_s", opt(r.flow_rate_std_beads_per_s)},
          {"a", opt(r.a)},
          {"b", opt(r.b)},
          {"phi_c", opt(r.phi_c)},
          {"v_c_cm_s", opt(r.v_c_cm_s)}};
}

}  // namespace

void QueryOptions::add_filters(CLI::App& c) {
  c.add_option("--beta", beta, "Hopper angle in degrees, or a range 0..30")->group("Filters");
  c.add_option("--radius", radius, "Orifice radius, or a range 1cm..2.5cm")->group("Filters");
  c.add_option("--gap", gap, "Plate gap, or a range 1.05d..1.2d")->group("Filters");
  c.add_option("--wall-friction", wall_friction, "Bead-plate friction, or a range 0..0.4")
      ->group("Filters");
  c.add_option("--state", state, "How the run ended: measured, clogged, emptied, ...")
      ->group("Filters");
  c.add_option("--owner", owner, "Who ran it")->group("Filters");
}

void QueryOptions::add_store(CLI::App& c) {
  c.add_flag("--local", local, "This machine's store (the runs of `siloflow run`)")->group("Store");
  c.add_option("--db", db, "The store file (default: the per-user store of `siloflow run`)")
      ->group("Store");
}

storage::RunQuery QueryOptions::resolve() const {
  storage::RunQuery q;
  q.beta_deg = parse_filter(beta, "--beta", parse_beta_deg);
  q.orifice_radius_cm = parse_filter(radius, "--radius", parse_radius_cm);
  q.gap_over_d = parse_filter(gap, "--gap", parse_gap_over_d);
  q.wall_friction = parse_filter(wall_friction, "--wall-friction", parse_friction);
  if (!state.empty()) q.state = state;
  if (!owner.empty()) q.owner = owner;
  return q;
}

std::string QueryOptions::store_path() const {
  return db.empty() ? storage::default_store_path() : db;
}

int runs_command(const QueryOptions& o) {
  const auto query = o.resolve();
  storage::RunStore store(o.store_path());
  const auto runs = store.query(query);
  print_runs(runs, o);
  if (runs.empty() && !o.json && !o.csv) {
    std::fprintf(stderr, "no runs match in %s\n", store.path().c_str());
  }
  return 0;
}

void print_runs(const std::vector<storage::RunRecord>& unsorted, const QueryOptions& o) {
  static const std::map<std::string, double (*)(const storage::RunRecord&)> keys = {
      {"id", [](const storage::RunRecord& r) { return static_cast<double>(r.id); }},
      {"beta", [](const storage::RunRecord& r) { return r.beta_deg; }},
      {"R", [](const storage::RunRecord& r) { return r.orifice_radius_cm; }},
      {"gap", [](const storage::RunRecord& r) { return r.gap_over_d; }},
      {"mu_w", [](const storage::RunRecord& r) { return r.wall_friction; }},
      {"Q", [](const storage::RunRecord& r) { return r.flow_rate_beads_per_s.value_or(-1.0); }},
  };
  const auto key = keys.find(o.sort);
  if (key == keys.end()) {
    throw UsageError("--sort: '" + o.sort + "' is not a column (id, beta, R, gap, mu_w, Q)");
  }
  std::vector<storage::RunRecord> runs = unsorted;
  std::stable_sort(runs.begin(), runs.end(),
                   [&](const auto& a, const auto& b) { return key->second(a) < key->second(b); });
  if (o.json) {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& r : runs) out.push_back(run_summary_json(r));
    std::cout << out.dump(2) << "\n";
    return;
  }
  if (o.csv) {
    std::cout << "id,beta_deg,orifice_radius_cm,gap_over_d,wall_friction,flow_rate_beads_per_s,"
                 "flow_rate_std_beads_per_s,a,b,phi_c,v_c_cm_s,state\n";
    for (const auto& r : runs) {
      std::printf("%lld,%.12g,%.12g,%.12g,%.12g,%s,%s,%s,%s,%s,%s,%s\n",
                  static_cast<long long>(r.id), r.beta_deg, r.orifice_radius_cm, r.gap_over_d,
                  r.wall_friction, fmt(r.flow_rate_beads_per_s, "%.12g").c_str(),
                  fmt(r.flow_rate_std_beads_per_s, "%.12g").c_str(), fmt(r.a, "%.12g").c_str(),
                  fmt(r.b, "%.12g").c_str(), fmt(r.phi_c, "%.12g").c_str(),
                  fmt(r.v_c_cm_s, "%.12g").c_str(), r.state.c_str());
    }
    return;
  }
  std::printf("%5s %6s %7s %6s %6s %17s %6s %6s %6s %8s  %s\n", "id", "beta", "R", "gap", "mu_w",
              "Q (beads/s)", "a", "b", "phi_c", "v_c", "state");
  std::printf("%5s %6s %7s %6s %6s %17s %6s %6s %6s %8s\n", "", "deg", "cm", "d", "", "", "", "",
              "", "cm/s");
  for (const auto& r : runs) {
    const std::string q = r.flow_rate_beads_per_s ? fmt(r.flow_rate_beads_per_s, "%.0f") + " +- " +
                                                        fmt(r.flow_rate_std_beads_per_s, "%.0f")
                                                  : "-";
    std::printf("%5lld %6.1f %7.3f %6.3f %6.3f %17s %6s %6s %6s %8s  %s\n",
                static_cast<long long>(r.id), r.beta_deg, r.orifice_radius_cm, r.gap_over_d,
                r.wall_friction, q.c_str(), fmt(r.a, "%.3f").c_str(), fmt(r.b, "%.3f").c_str(),
                fmt(r.phi_c, "%.3f").c_str(), fmt(r.v_c_cm_s, "%.1f").c_str(), r.state.c_str());
  }
}

int show_command(std::int64_t id, const QueryOptions& o) {
  storage::RunStore store(o.store_path());
  const auto run = store.get(id);
  if (!run) {
    std::fprintf(stderr, "siloflow show: no run %lld in %s\n", static_cast<long long>(id),
                 store.path().c_str());
    return 1;
  }
  auto whole = nlohmann::ordered_json::parse(run->result_json);
  nlohmann::ordered_json out = run_summary_json(*run);
  for (auto it = whole.begin(); it != whole.end(); ++it) {
    if (!out.contains(it.key())) out[it.key()] = it.value();
  }
  if (o.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("run %lld  (%s, %s, by %s, engine %s, seed %llu)\n", static_cast<long long>(run->id),
              run->state.c_str(), run->created_at.c_str(), run->owner.c_str(),
              run->engine_version.c_str(), static_cast<unsigned long long>(run->seed));
  std::printf("parameters:\n");
  for (auto it = out["parameters"].begin(); it != out["parameters"].end(); ++it) {
    std::printf("  %-28s %s\n", it.key().c_str(), it.value().dump().c_str());
  }
  std::printf("results:\n");
  std::printf("  %-28s %s +- %s\n", "flow_rate_beads_per_s",
              fmt(run->flow_rate_beads_per_s, "%.1f").c_str(),
              fmt(run->flow_rate_std_beads_per_s, "%.1f").c_str());
  std::printf("  %-28s %zu\n", "flow_rate_blocks", run->blocks.size());
  for (const char* key : {"a", "b", "phi_c", "v_c", "j_c"}) {
    const auto& f = out["fit"][key];
    std::printf("  %-28s %s\n", key,
                f.is_null() ? "-"
                            : (fmt(f["value"].get<double>(), "%.4g") + " +- " +
                               fmt(f["error"].get<double>(), "%.2g"))
                                  .c_str());
  }
  return 0;
}

}  // namespace siloflow::cli
