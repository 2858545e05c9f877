#include "storage/run_store.h"

#include "storage/run_columns.h"
#include "storage/run_row.h"

#include <algorithm>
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
    // 4: one name per quantity (the columns are RunSummary's fields, storage/run_columns.h), and
    // the report as a siloflow.v1.RunReport message. RunStore::move_reports_into_messages
    // converts each stored JSON report and drops the JSON columns.
    R"sql(
ALTER TABLE runs RENAME COLUMN id TO run_id;
ALTER TABLE runs RENAME COLUMN beta_deg TO hopper_angle_deg;
ALTER TABLE runs RENAME COLUMN wall_friction TO plate_friction;
ALTER TABLE runs RENAME COLUMN flow_rate_beads_per_s TO flow_rate_mean_beads_per_s;
ALTER TABLE runs ADD COLUMN report BLOB NOT NULL DEFAULT x'';
)sql",
    // 5: one submission per owner and job. The owner's first request id for a job is kept (the
    // one that created it, when it did); a later deduplicated submit of the same work adds no row,
    // so the table is bounded by jobs x owners, and its retry finds the same job again by its key.
    R"sql(
DELETE FROM submissions WHERE rowid NOT IN
  (SELECT MIN(rowid) FROM submissions GROUP BY owner, job_id);
CREATE TABLE IF NOT EXISTS store_probe (id INTEGER PRIMARY KEY CHECK (id = 1),
  written_at TEXT NOT NULL);
CREATE UNIQUE INDEX submissions_by_owner_job ON submissions (owner, job_id);
-- The four parameters a query ranges over, in an R*Tree: a box query touches the runs in the box,
-- where an index on (β, R, ε, μ_w) can only range over β (a query over 10^5 runs: 1 ms, not 7).
-- Its coordinates are 32-bit floats rounded outwards, so it finds a superset that the exact
-- filters on runs then narrow. Triggers keep it in step with the runs table.
CREATE VIRTUAL TABLE runs_box USING rtree(run_id, hopper_angle_lo, hopper_angle_hi,
  orifice_radius_lo, orifice_radius_hi, gap_lo, gap_hi, plate_friction_lo, plate_friction_hi);
INSERT INTO runs_box SELECT run_id, hopper_angle_deg, hopper_angle_deg, orifice_radius_cm,
  orifice_radius_cm, gap_over_d, gap_over_d, plate_friction, plate_friction FROM runs;
CREATE TRIGGER runs_box_insert AFTER INSERT ON runs BEGIN
  INSERT INTO runs_box VALUES (new.run_id, new.hopper_angle_deg, new.hopper_angle_deg,
    new.orifice_radius_cm, new.orifice_radius_cm, new.gap_over_d, new.gap_over_d,
    new.plate_friction, new.plate_friction);
END;
CREATE TRIGGER runs_box_update AFTER UPDATE OF hopper_angle_deg, orifice_radius_cm, gap_over_d,
  plate_friction ON runs BEGIN
  UPDATE runs_box SET hopper_angle_lo = new.hopper_angle_deg, hopper_angle_hi = new.hopper_angle_deg,
    orifice_radius_lo = new.orifice_radius_cm, orifice_radius_hi = new.orifice_radius_cm,
    gap_lo = new.gap_over_d, gap_hi = new.gap_over_d, plate_friction_lo = new.plate_friction,
    plate_friction_hi = new.plate_friction WHERE run_id = new.run_id;
END;
CREATE TRIGGER runs_box_delete AFTER DELETE ON runs BEGIN
  DELETE FROM runs_box WHERE run_id = old.run_id;
END;
)sql",
    // 6: a job's label, a note for people (siloflow.v1.Job.label).
    R"sql(
ALTER TABLE jobs ADD COLUMN label TEXT NOT NULL DEFAULT '';
)sql",
    // 7: the reports in a table of their own. A paper-scale report is megabytes (one entry per
    // exit-line crossing), and SQLite reads a row's columns in order, through its overflow pages:
    // with the report inside the row, a column added after it (diameter_cm, ...) made every listing
    // read every report. The rows are now a few hundred bytes; a report is read by get() alone.
    R"sql(
CREATE TABLE run_reports (
  run_id INTEGER PRIMARY KEY REFERENCES runs (run_id) ON DELETE CASCADE,
  report BLOB NOT NULL
);
INSERT INTO run_reports SELECT run_id, report FROM runs;
ALTER TABLE runs DROP COLUMN report;
)sql",
    // 8: the flow rate's standard error from batches of blocks (core/measure/flow_rate_error.h:
    // the blocks are correlated, and std/√n understated it). RunStore::take_flow_rate_errors
    // takes it again for every stored run from its blocks, in its report and its row (with the
    // row's drift, whose error the same rule gives); no table changes. Every run inserted since
    // is given it the same way (take_flow_rate_error), whatever build measured it.
    "",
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

v1::RunSummary read_row(const Statement& s, const std::vector<Column>& columns = run_columns()) {
  v1::RunSummary row;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    read_column(s, static_cast<int>(i), &row, columns[i]);
  }
  return row;
}

// The stored report in `column` of a row (run_reports.report).
v1::RunReport parsed_report(const Statement& s, int column) {
  v1::RunReport report;
  if (!report.ParseFromString(s.blob(column))) throw StoreError("an unreadable report");
  return report;
}

// UPDATE runs SET every column but run_id, for one run.
void rewrite_row(Database& db, const v1::RunSummary& row) {
  std::string sql = "UPDATE runs SET ";
  const auto& columns = run_columns();
  for (std::size_t i = 1; i < columns.size(); ++i) {
    sql += (i > 1 ? ", " : "") + columns[i]->name() + " = ?" + std::to_string(i);
  }
  const int id_index = static_cast<int>(columns.size());
  sql += " WHERE run_id = ?" + std::to_string(id_index);
  Statement s(db.handle(), sql);
  for (std::size_t i = 1; i < columns.size(); ++i) {
    bind_column(s, static_cast<int>(i), row, columns[i]);
  }
  s.bind(id_index, row.run_id());
  s.run();
}

}  // namespace

RunStore::RunStore(const std::string& path, Access access) : db_(path, access) {
  if (access == Access::read_write) {
    migrate();
  } else if (const int have = schema_version(); have != kSchemaVersion) {
    throw StoreError("run store " + path + " has schema version " + std::to_string(have) +
                     ", not " + std::to_string(kSchemaVersion) + "; open it to write first");
  }
}

int RunStore::schema_version() {
  Statement s(db_.handle(), "PRAGMA user_version");
  s.step();
  return static_cast<int>(s.integer(0));
}

std::int64_t RunStore::run_count() {
  Statement s(db_.handle(), "SELECT COUNT(*) FROM runs");
  s.step();
  return s.integer(0);
}

void RunStore::probe_write() {
  Statement s(db_.handle(),
              "INSERT INTO store_probe (id, written_at) VALUES (1, ?1) "
              "ON CONFLICT (id) DO UPDATE SET written_at = excluded.written_at");
  s.bind(1, utc_now()).run();
}

void RunStore::migrate() {
  Transaction t(db_);
  const int have = schema_version();
  if (have > kSchemaVersion) {
    throw StoreError("run store " + db_.path() + " has schema version " + std::to_string(have) +
                     ", newer than this siloflow understands (" + std::to_string(kSchemaVersion) +
                     "); upgrade siloflow");
  }
  for (int v = have; v < kSchemaVersion; ++v) {
    db_.exec(kMigrations[v]);
    if (v + 1 == 4) move_reports_into_messages();
    if (v + 1 == 8) take_flow_rate_errors();
  }
  // A field added to RunSummary since this store was written: its column, filled from the reports.
  if (ensure_run_columns(db_)) {
    rederive_rows("report FROM runs JOIN run_reports USING (run_id)", parsed_report);
  }
  // Only a store that changed is written: one on a full disk still opens, to be read.
  if (have != kSchemaVersion) db_.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  t.commit();
}

void RunStore::rederive_rows(const std::string& report_from, const ReportReader& read_report,
                             const ReportWriter& write_report) {
  // Run by run, not every report read first: a paper-scale report is megabytes.
  std::vector<std::int64_t> ids;
  {
    Statement s(db_.handle(), "SELECT run_id FROM runs ORDER BY run_id");
    while (s.step()) ids.push_back(s.integer(0));
  }
  const int column = static_cast<int>(run_columns().size());
  for (const std::int64_t id : ids) {
    v1::RunSummary old_row;
    std::optional<v1::RunReport> report;
    {
      Statement s(db_.handle(),
                  "SELECT " + run_column_list() + ", " + report_from + " WHERE run_id = ?1");
      s.bind(1, id);
      if (!s.step()) continue;
      try {
        report = read_report(s, column);
      } catch (const StoreError&) {
        // A report that cannot be read keeps its row as it was: the run stays listed.
      }
      old_row = read_row(s);
    }
    if (!report) continue;
    v1::RunSummary row = summary_of(*report);
    row.set_run_id(old_row.run_id());
    row.set_job_key(old_row.job_key());
    row.set_created_at(old_row.created_at());
    row.set_owner(old_row.owner());
    rewrite_row(db_, row);
    if (write_report) write_report(row.run_id(), *report);
  }
}

void RunStore::move_reports_into_messages() {
  ensure_run_columns(db_);
  // Step 4's stores keep the report in runs.report (step 7 moves it out).
  rederive_rows(
      "result_json FROM runs",
      [](const Statement& s, int column) { return report_from_legacy_json(s.text(column)); },
      [this](std::int64_t run_id, const v1::RunReport& report) {
        Statement s(db_.handle(), "UPDATE runs SET report = ?1 WHERE run_id = ?2");
        s.bind_blob(1, report.SerializeAsString()).bind(2, run_id).run();
      });
  db_.exec("ALTER TABLE runs DROP COLUMN parameters_json");
  db_.exec("ALTER TABLE runs DROP COLUMN result_json");
}

void RunStore::take_flow_rate_errors() {
  ensure_run_columns(db_);
  rederive_rows(
      "report FROM runs JOIN run_reports USING (run_id)",
      [](const Statement& s, int column) {
        v1::RunReport report = parsed_report(s, column);
        take_flow_rate_error(report);
        return report;
      },
      [this](std::int64_t run_id, const v1::RunReport& report) {
        Statement s(db_.handle(), "UPDATE run_reports SET report = ?1 WHERE run_id = ?2");
        s.bind_blob(1, report.SerializeAsString()).bind(2, run_id).run();
      });
}

std::int64_t RunStore::insert(const v1::RunReport& report, const std::string& job_key,
                              const std::string& owner) {
  Transaction t(db_);
  const std::int64_t id = insert_within(report, job_key, owner);
  t.commit();
  return id;
}

std::int64_t RunStore::insert_within(const v1::RunReport& measured, const std::string& job_key,
                                     const std::string& owner) {
  v1::RunReport report = measured;
  take_flow_rate_error(report);
  v1::RunSummary row = summary_of(report);
  row.set_job_key(job_key);
  row.set_owner(owner);
  row.set_created_at(utc_now());
  const auto& columns = run_columns();
  std::string names, places;
  for (std::size_t i = 1; i < columns.size(); ++i) {
    names += (i > 1 ? ", " : "") + columns[i]->name();
    places += (i > 1 ? ", ?" : "?") + std::to_string(i);
  }
  Statement s(db_.handle(), "INSERT INTO runs (" + names + ") VALUES (" + places + ")");
  for (std::size_t i = 1; i < columns.size(); ++i) {
    bind_column(s, static_cast<int>(i), row, columns[i]);
  }
  s.run();
  const std::int64_t id = db_.last_insert_id();
  Statement whole(db_.handle(), "INSERT INTO run_reports (run_id, report) VALUES (?1, ?2)");
  whole.bind(1, id).bind_blob(2, report.SerializeAsString()).run();
  Statement blocks(db_.handle(),
                   "INSERT INTO flow_blocks (run_id, block, t_start_s, t_end_s, rate_beads_per_s) "
                   "VALUES (?1, ?2, ?3, ?4, ?5)");
  for (const auto& b : report.flow_rate().blocks()) {
    blocks.reset();
    blocks.bind(1, id).bind(2, std::int64_t{b.index()}).bind(3, b.t_start_s());
    blocks.bind(4, b.t_end_s()).bind(5, b.rate_beads_per_s()).run();
  }
  Statement bins(db_.handle(),
                 "INSERT INTO profile_bins (run_id, bin, x_over_r, x_cm, phi, vz_cm_s, vx_cm_s, "
                 "count) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  const auto& p = report.profiles();
  for (int k = 0; k < p.x_over_r_size(); ++k) {
    bins.reset();
    bins.bind(1, id).bind(2, std::int64_t{k}).bind(3, p.x_over_r(k));
    bins.bind(4, k < p.x_cm_size() ? p.x_cm(k) : 0.0).bind(5, p.phi(k)).bind(6, p.vz_cm_s(k));
    bins.bind(7, p.vx_cm_s(k)).bind(8, std::int64_t{p.counts(k)}).run();
  }
  return id;
}

// The WHERE clause of a query's ranges and filters, and the values to bind to it, from ?2 on (?1
// is the caller's).
struct RunStore::Selection {
  std::string where;
  std::vector<std::pair<int, double>> reals;
  std::vector<std::pair<int, std::string>> texts;
  int next = 2;  // the first parameter after the selection's
  void bind(Statement& s) const {
    for (const auto& [i, v] : reals) s.bind(i, v);
    for (const auto& [i, v] : texts) s.bind(i, v);
  }
};

RunStore::Selection RunStore::select(const v1::QueryRunsRequest& q) {
  Selection sel;
  // Each range twice: on the R*Tree of the parameters (runs_box: the candidates, fast) and on
  // the runs themselves (exact). Both with the same bound parameters.
  std::string box;
  auto range = [&](const char* column, const char* box_column, bool has, const v1::Range& r) {
    if (!has) return;
    const std::string lo = "?" + std::to_string(sel.next), hi = "?" + std::to_string(sel.next + 1);
    sel.where += std::string(" AND ") + column + " BETWEEN " + lo + " AND " + hi;
    box += std::string(box.empty() ? "" : " AND ") + box_column + "_hi >= " + lo + " AND " +
           box_column + "_lo <= " + hi;
    sel.reals.push_back({sel.next++, r.lo() - tolerance(r.lo())});
    sel.reals.push_back({sel.next++, r.hi() + tolerance(r.hi())});
  };
  range("hopper_angle_deg", "hopper_angle", q.has_hopper_angle_deg(), q.hopper_angle_deg());
  range("orifice_radius_cm", "orifice_radius", q.has_orifice_radius_cm(), q.orifice_radius_cm());
  range("gap_over_d", "gap", q.has_gap_over_d(), q.gap_over_d());
  range("plate_friction", "plate_friction", q.has_plate_friction(), q.plate_friction());
  if (!box.empty()) sel.where += " AND run_id IN (SELECT run_id FROM runs_box WHERE " + box + ")";
  auto equals = [&](const char* column, bool has, const std::string& v) {
    if (!has) return;
    sel.where += std::string(" AND ") + column + " = ?" + std::to_string(sel.next);
    sel.texts.push_back({sel.next++, v});
  };
  equals("state", q.has_state(), q.state());
  equals("owner", q.has_owner(), q.owner());
  return sel;
}

std::vector<v1::RunSummary> RunStore::query(const v1::QueryRunsRequest& q,
                                            std::string* next_page_token) {
  return query_page(q, run_columns(), next_page_token);
}

std::vector<v1::RunSummary> RunStore::query_page(const v1::QueryRunsRequest& q,
                                                 const std::vector<Column>& columns,
                                                 std::string* next_page_token) {
  const Selection sel = select(q);
  const std::string sql = "SELECT " + column_list(columns) + " FROM runs WHERE run_id > ?1" +
                          sel.where + " ORDER BY run_id LIMIT ?" + std::to_string(sel.next);
  std::int64_t after = 0;
  if (!q.page_token().empty()) {
    try {
      after = std::stoll(q.page_token());
    } catch (const std::exception&) {
      throw StoreError("page_token '" + q.page_token() + "' is not one this store gave");
    }
  }
  Statement s(db_.handle(), sql);
  s.bind(1, after);
  sel.bind(s);
  const int limit = q.page_size() > 0 ? std::min(q.page_size(), kMaxPageSize) : kMaxPageSize;
  s.bind(sel.next, std::int64_t{limit});
  std::vector<v1::RunSummary> out;
  while (s.step()) out.push_back(read_row(s, columns));
  if (next_page_token) {
    const bool full = static_cast<int>(out.size()) == limit;
    *next_page_token = full ? std::to_string(out.back().run_id()) : std::string();
  }
  return out;
}

RunStore::SortedPage RunStore::query_sorted(const v1::QueryRunsRequest& q,
                                            const std::string& column, bool descending,
                                            std::int64_t offset, int limit) {
  const auto& columns = run_columns();
  if (std::none_of(columns.begin(), columns.end(), [&](Column c) { return c->name() == column; })) {
    throw StoreError("sort: '" + column + "' is not a column of the runs");
  }
  if (offset < 0) throw StoreError("offset must not be negative, got " + std::to_string(offset));
  limit = std::clamp(limit, 1, kMaxPageSize);
  const Selection sel = select(q);
  SortedPage page;
  {
    // ?1 is the keyset query's (the selection's own start at ?2): unused here.
    Statement count(db_.handle(), "SELECT COUNT(*) FROM runs WHERE 1" + sel.where);
    sel.bind(count);
    count.step();
    page.total = count.integer(0);
  }
  // An absent value (a run with no fit) sorts last either way; ties in run_id order. Only the
  // keys are sorted, and the page's rows read after: a page from offset 5000 of 10^4 runs, 30 ->
  // 15 ms (the sorter no longer carries whole rows).
  const std::string order = " ORDER BY sort_key IS NULL, sort_key" +
                            std::string(descending ? " DESC" : " ASC") + ", run_id";
  Statement s(db_.handle(), "SELECT " + run_column_list() + " FROM (SELECT run_id, " + column +
                                " AS sort_key FROM runs WHERE 1" + sel.where + order + " LIMIT ?" +
                                std::to_string(sel.next) + " OFFSET ?" +
                                std::to_string(sel.next + 1) +
                                ") AS page JOIN runs USING (run_id)" + order);
  sel.bind(s);
  s.bind(sel.next, std::int64_t{limit}).bind(sel.next + 1, offset);
  while (s.step()) page.runs.push_back(read_row(s));
  return page;
}

std::vector<v1::RunSummary> RunStore::query_all(v1::QueryRunsRequest request,
                                                const std::vector<std::string>& fields) {
  const std::vector<Column> columns = fields.empty() ? run_columns() : columns_named(fields);
  std::vector<v1::RunSummary> out;
  std::string next;
  request.set_page_size(kMaxPageSize);
  do {
    for (auto& r : query_page(request, columns, &next)) out.push_back(std::move(r));
    request.set_page_token(next);
  } while (!next.empty());
  return out;
}

std::optional<v1::RunResult> RunStore::get(std::int64_t id) {
  Statement s(db_.handle(), "SELECT " + run_column_list() +
                                ", report FROM runs JOIN run_reports USING (run_id) "
                                "WHERE run_id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  v1::RunResult out;
  *out.mutable_summary() = read_row(s);
  if (!out.mutable_report()->ParseFromString(s.blob(static_cast<int>(run_columns().size())))) {
    throw StoreError("run " + std::to_string(id) + "'s report cannot be read");
  }
  return out;
}

std::optional<std::int64_t> RunStore::newest_run_with_key(const std::string& job_key) {
  Statement s(db_.handle(), "SELECT MAX(run_id) FROM runs WHERE job_key = ?1");
  s.bind(1, job_key);
  if (!s.step() || s.is_null(0)) return std::nullopt;
  return s.integer(0);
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

}  // namespace siloflow::storage
