#include "storage/run_store.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

namespace siloflow::storage {
namespace {

// Each entry takes the schema from version i to i + 1. Never edit one that has shipped: add more.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  job_key TEXT NOT NULL,
  created_at TEXT NOT NULL,
  owner TEXT NOT NULL,
  state TEXT NOT NULL,
  beta_deg REAL NOT NULL,
  orifice_radius_cm REAL NOT NULL,
  gap_over_d REAL NOT NULL,
  wall_friction REAL NOT NULL,
  width_cm REAL NOT NULL,
  bead_count INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  engine_version TEXT NOT NULL,
  flow_rate_beads_per_s REAL,
  flow_rate_std_beads_per_s REAL,
  a REAL, b REAL, phi_c REAL, v_c_cm_s REAL,
  parameters_json TEXT NOT NULL,
  result_json TEXT NOT NULL
);
CREATE INDEX runs_by_parameters ON runs (beta_deg, orifice_radius_cm, gap_over_d, wall_friction);
CREATE INDEX runs_by_job_key ON runs (job_key);
CREATE TABLE flow_blocks (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  block INTEGER NOT NULL,
  t_start_s REAL NOT NULL,
  t_end_s REAL NOT NULL,
  rate_beads_per_s REAL NOT NULL,
  PRIMARY KEY (run_id, block)
);
CREATE TABLE profile_bins (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  bin INTEGER NOT NULL,
  x_over_r REAL NOT NULL,
  x_cm REAL NOT NULL,
  phi REAL NOT NULL,
  vz_cm_s REAL NOT NULL,
  vx_cm_s REAL NOT NULL,
  count INTEGER NOT NULL,
  PRIMARY KEY (run_id, bin)
);
)sql",
    // 2: the job queue. Every submit is recorded (its request_id makes a retry idempotent) and
    // points at the job doing the work; identical work shares one job.
    R"sql(
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  job_key TEXT NOT NULL,
  owner TEXT NOT NULL,
  state TEXT NOT NULL,
  priority INTEGER NOT NULL,
  spec BLOB NOT NULL,
  sweep_id TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_id TEXT NOT NULL DEFAULT '',
  worker_id TEXT NOT NULL DEFAULT '',
  lease_expires_ms INTEGER NOT NULL DEFAULT 0,
  run_id INTEGER REFERENCES runs (id),
  message TEXT NOT NULL DEFAULT '',
  checkpoint BLOB
);
CREATE INDEX jobs_by_state ON jobs (state, priority, id);
CREATE INDEX jobs_by_job_key ON jobs (job_key, state);
CREATE TABLE submissions (
  request_id TEXT PRIMARY KEY,
  job_id INTEGER NOT NULL REFERENCES jobs (id),
  owner TEXT NOT NULL,
  created_at TEXT NOT NULL
);
)sql",
    // 3: what a job's checkpoint is (the blob itself is in jobs.checkpoint since 2), so that a
    // listing can show how far a job had come without reading the blob.
    R"sql(
ALTER TABLE jobs ADD COLUMN checkpoint_step INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN checkpoint_sim_time_s REAL NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN checkpoint_at TEXT NOT NULL DEFAULT '';
)sql",
};

}  // namespace

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

namespace {

double tolerance(double v) {
  return 1e-9 + 1e-6 * std::fabs(v);
}

constexpr const char* kRunColumns =
    "id, job_key, created_at, owner, state, beta_deg, orifice_radius_cm, gap_over_d, "
    "wall_friction, width_cm, bead_count, seed, engine_version, flow_rate_beads_per_s, "
    "flow_rate_std_beads_per_s, a, b, phi_c, v_c_cm_s, parameters_json, result_json";

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.id = s.integer(0);
  r.job_key = s.text(1);
  r.created_at = s.text(2);
  r.owner = s.text(3);
  r.state = s.text(4);
  r.beta_deg = s.real(5);
  r.orifice_radius_cm = s.real(6);
  r.gap_over_d = s.real(7);
  r.wall_friction = s.real(8);
  r.width_cm = s.real(9);
  r.bead_count = s.integer(10);
  r.seed = static_cast<std::uint64_t>(s.integer(11));
  r.engine_version = s.text(12);
  r.flow_rate_beads_per_s = s.optional_real(13);
  r.flow_rate_std_beads_per_s = s.optional_real(14);
  r.a = s.optional_real(15);
  r.b = s.optional_real(16);
  r.phi_c = s.optional_real(17);
  r.v_c_cm_s = s.optional_real(18);
  r.parameters_json = s.text(19);
  r.result_json = s.text(20);
  return r;
}

}  // namespace

RunStore::RunStore(const std::string& path) : db_(path) {
  migrate();
}

int RunStore::schema_version() {
  Statement s(db_.handle(), "PRAGMA user_version");
  s.step();
  return static_cast<int>(s.integer(0));
}

void RunStore::migrate() {
  Transaction t(db_);
  const int have = schema_version();
  if (have > kSchemaVersion) {
    throw StoreError("run store " + db_.path() + " has schema version " + std::to_string(have) +
                     ", newer than this siloflow understands (" + std::to_string(kSchemaVersion) +
                     "); upgrade siloflow");
  }
  for (int v = have; v < kSchemaVersion; ++v) db_.exec(kMigrations[v]);
  db_.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  t.commit();
}

std::int64_t RunStore::insert(RunRecord r) {
  Transaction t(db_);
  const std::int64_t id = insert_within(std::move(r));
  t.commit();
  return id;
}

std::int64_t RunStore::insert_within(RunRecord r) {
  if (r.created_at.empty()) r.created_at = utc_now();
  Statement s(db_.handle(),
              "INSERT INTO runs (job_key, created_at, owner, state, beta_deg, orifice_radius_cm, "
              "gap_over_d, wall_friction, width_cm, bead_count, seed, engine_version, "
              "flow_rate_beads_per_s, flow_rate_std_beads_per_s, a, b, phi_c, v_c_cm_s, "
              "parameters_json, result_json) VALUES "
              "(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, "
              "?19, ?20)");
  s.bind(1, r.job_key).bind(2, r.created_at).bind(3, r.owner).bind(4, r.state);
  s.bind(5, r.beta_deg).bind(6, r.orifice_radius_cm).bind(7, r.gap_over_d).bind(8, r.wall_friction);
  s.bind(9, r.width_cm).bind(10, r.bead_count).bind(11, static_cast<std::int64_t>(r.seed));
  s.bind(12, r.engine_version).bind(13, r.flow_rate_beads_per_s);
  s.bind(14, r.flow_rate_std_beads_per_s).bind(15, r.a).bind(16, r.b).bind(17, r.phi_c);
  s.bind(18, r.v_c_cm_s).bind(19, r.parameters_json).bind(20, r.result_json);
  s.run();
  const std::int64_t id = db_.last_insert_id();
  Statement blocks(db_.handle(),
                   "INSERT INTO flow_blocks (run_id, block, t_start_s, t_end_s, rate_beads_per_s) "
                   "VALUES (?1, ?2, ?3, ?4, ?5)");
  for (const auto& b : r.blocks) {
    blocks.reset();
    blocks.bind(1, id).bind(2, std::int64_t{b.index}).bind(3, b.t_start_s).bind(4, b.t_end_s);
    blocks.bind(5, b.rate_beads_per_s).run();
  }
  Statement bins(db_.handle(),
                 "INSERT INTO profile_bins (run_id, bin, x_over_r, x_cm, phi, vz_cm_s, vx_cm_s, "
                 "count) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  for (std::size_t k = 0; k < r.profile.size(); ++k) {
    const auto& p = r.profile[k];
    bins.reset();
    bins.bind(1, id).bind(2, static_cast<std::int64_t>(k)).bind(3, p.x_over_r).bind(4, p.x_cm);
    bins.bind(5, p.phi).bind(6, p.vz_cm_s).bind(7, p.vx_cm_s).bind(8, std::int64_t{p.count}).run();
  }
  return id;
}

std::vector<RunRecord> RunStore::query(const RunQuery& q) {
  std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs WHERE id > ?1";
  int next = 2;
  std::vector<std::pair<int, double>> reals;
  std::vector<std::pair<int, std::string>> texts;
  auto range = [&](const char* column, const std::optional<Range>& r) {
    if (!r) return;
    sql += std::string(" AND ") + column + " BETWEEN ?" + std::to_string(next) + " AND ?" +
           std::to_string(next + 1);
    reals.push_back({next++, r->lo - tolerance(r->lo)});
    reals.push_back({next++, r->hi + tolerance(r->hi)});
  };
  range("beta_deg", q.beta_deg);
  range("orifice_radius_cm", q.orifice_radius_cm);
  range("gap_over_d", q.gap_over_d);
  range("wall_friction", q.wall_friction);
  auto equals = [&](const char* column, const std::optional<std::string>& v) {
    if (!v) return;
    sql += std::string(" AND ") + column + " = ?" + std::to_string(next);
    texts.push_back({next++, *v});
  };
  equals("state", q.state);
  equals("owner", q.owner);
  sql += " ORDER BY id LIMIT ?" + std::to_string(next);
  Statement s(db_.handle(), sql);
  s.bind(1, q.after_id);
  for (const auto& [i, v] : reals) s.bind(i, v);
  for (const auto& [i, v] : texts) s.bind(i, v);
  s.bind(next, std::int64_t{q.limit});
  std::vector<RunRecord> out;
  while (s.step()) out.push_back(read_run(s));
  return out;
}

std::optional<RunRecord> RunStore::get(std::int64_t id) {
  Statement s(db_.handle(), std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  RunRecord r = read_run(s);
  Statement b(db_.handle(),
              "SELECT block, t_start_s, t_end_s, rate_beads_per_s FROM flow_blocks "
              "WHERE run_id = ?1 ORDER BY block");
  b.bind(1, id);
  while (b.step()) {
    r.blocks.push_back({static_cast<int>(b.integer(0)), b.real(1), b.real(2), b.real(3)});
  }
  Statement p(db_.handle(),
              "SELECT x_over_r, x_cm, phi, vz_cm_s, vx_cm_s, count FROM profile_bins "
              "WHERE run_id = ?1 ORDER BY bin");
  p.bind(1, id);
  while (p.step()) {
    r.profile.push_back(
        {p.real(0), p.real(1), p.real(2), p.real(3), p.real(4), static_cast<int>(p.integer(5))});
  }
  return r;
}

std::string default_store_path() {
  std::filesystem::path base;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) {
    base = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    base = std::filesystem::path(home) / ".local" / "share";
  } else {
    base = ".";
  }
  base /= "siloflow";
  std::filesystem::create_directories(base);
  return (base / "runs.sqlite").string();
}

std::string fingerprint(const std::string& canonical) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : canonical) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace siloflow::storage
