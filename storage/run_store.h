// The run store: every finished run with every parameter, indexed by (β, R, ε, μ_w), its flow-rate
// blocks and exit-line profiles, in one SQLite file (WAL). The schema carries a version and
// migrates itself forward when the store is opened.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/sqlite_db.h"

namespace siloflow::storage {

inline constexpr int kSchemaVersion = 3;

struct StoredBlock {
  int index;
  double t_start_s, t_end_s, rate_beads_per_s;
};

struct StoredProfileBin {
  double x_over_r, x_cm, phi, vz_cm_s, vx_cm_s;
  int count;
};

struct RunRecord {
  std::int64_t id = 0;     // assigned by the store
  std::string job_key;     // hash of the canonical parameters, engine version and seed
  std::string created_at;  // UTC, ISO 8601; filled by the store when empty
  std::string owner;
  std::string state;  // how the run ended: measured, clogged, emptied, time_limit, failed, ...
  double beta_deg = 0, orifice_radius_cm = 0, gap_over_d = 0, wall_friction = 0;
  double width_cm = 0;
  std::int64_t bead_count = 0;
  std::uint64_t seed = 0;
  std::string engine_version;
  std::optional<double> flow_rate_beads_per_s, flow_rate_std_beads_per_s;
  std::optional<double> a, b, phi_c, v_c_cm_s;
  std::string parameters_json;  // every resolved parameter, units in the keys
  std::string result_json;      // the whole result
  std::vector<StoredBlock> blocks;
  std::vector<StoredProfileBin> profile;
};

// [lo, hi], matched with a tolerance for float noise (1e-6 relative, 1e-9 absolute).
struct Range {
  double lo, hi;
  static Range exactly(double v) { return {v, v}; }
};

struct RunQuery {
  std::optional<Range> beta_deg, orifice_radius_cm, gap_over_d, wall_friction;
  std::optional<std::string> state, owner;
  std::int64_t after_id = 0;  // paging: runs with a larger id
  int limit = 1000;
};

class RunStore {
 public:
  explicit RunStore(const std::string& path);

  // One transaction: the run, its blocks and its profile. Returns the new id.
  std::int64_t insert(RunRecord run);
  // The same inside a transaction the caller holds.
  std::int64_t insert_within(RunRecord run);
  // Runs in id order, without blocks and profiles (get() has them).
  std::vector<RunRecord> query(const RunQuery& q);
  std::optional<RunRecord> get(std::int64_t id);
  int schema_version();
  const std::string& path() const { return db_.path(); }
  Database& database() { return db_; }

 private:
  void migrate();
  Database db_;
};

// Now, UTC, ISO 8601 to the second.
std::string utc_now();

// The per-user default location: $XDG_DATA_HOME/siloflow/runs.sqlite, else
// ~/.local/share/siloflow/runs.sqlite. Creates the folder.
std::string default_store_path();

// 64-bit FNV-1a of a canonical text, as 16 hex digits.
std::string fingerprint(const std::string& canonical);

}  // namespace siloflow::storage
