// The SQLite run store: schema and migrations, a run round-trips whole, its row is RunSummary's
// fields, and the (β, R, ε, μ_w) queries tolerate float noise.
#include "storage/run_store.h"

#include <gtest/gtest.h>

#include <set>

#include "core/measure/flow_rate_error.h"
#include "storage/run_columns.h"
#include "tests/unit/temp_store.h"
#include "wire/job_key.h"

namespace siloflow::storage {
namespace {

class RunStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { path_ = siloflow::testing::temp_store_path("siloflow_store_"); }
  void TearDown() override { siloflow::testing::remove_store_files(path_); }
  // A measured run's report, with a velocity fit and no solid-fraction fit.
  static v1::RunReport report(double beta, double radius, double gap, double mu_w) {
    v1::RunReport r;
    r.set_engine_version("0.1.0");
    r.set_seed(12345);
    auto* p = r.mutable_parameters();
    p->set_hopper_angle_deg(beta);
    p->set_orifice_radius_cm(radius);
    p->set_gap_over_d(gap);
    p->set_plate_friction(mu_w);
    p->set_width_cm(10);
    p->set_diameter_cm(0.1);
    r.set_beads_initial(7979);
    r.mutable_discharge()->set_ended_by("measured");
    auto* q = r.mutable_flow_rate();
    q->set_mean_beads_per_s(6900);
    q->set_std_beads_per_s(800);
    for (int k = 0; k < 2; ++k) {
      auto* b = q->add_blocks();
      b->set_index(k);
      b->set_t_start_s(0.07 + 0.01 * k);
      b->set_t_end_s(0.08 + 0.01 * k);
      b->set_rate_beads_per_s(k ? 6800 : 7000);
    }
    r.mutable_fit()->mutable_a()->set_value(0.5);
    r.mutable_fit()->mutable_v_c_cm_s()->set_value(60);
    r.mutable_fit()->add_errors("phi(x): too few frames");
    auto* pr = r.mutable_profiles();
    for (double x : {-0.5, 0.5}) {
      pr->add_x_over_r(x), pr->add_x_cm(x * radius), pr->add_phi(0.6), pr->add_vz_cm_s(-40);
      pr->add_vx_cm_s(x), pr->add_counts(12);
    }
    return r;
  }
  static std::int64_t insert(RunStore& store, double beta, double radius, double gap, double mu_w) {
    return store.insert(report(beta, radius, gap, mu_w),
                        wire::fingerprint(std::to_string(beta) + std::to_string(radius)), "ana");
  }
  static v1::Range exactly(double v) {
    v1::Range r;
    r.set_lo(v), r.set_hi(v);
    return r;
  }
  std::string path_;
};

TEST_F(RunStoreTest, CreatesTheSchemaAndReopensWithoutMigratingTwice) {
  {
    RunStore store(path_);
    EXPECT_EQ(store.schema_version(), kSchemaVersion);
    insert(store, 0, 1, 1.1, 0.23);
  }
  RunStore again(path_);
  EXPECT_EQ(again.schema_version(), kSchemaVersion);
  EXPECT_EQ(again.query({}).size(), 1u);
}

TEST_F(RunStoreTest, TheRunsTableHasRunSummarysFieldsAsItsColumns) {
  RunStore store(path_);
  std::set<std::string> table, message;
  Statement info(store.database().handle(), "PRAGMA table_info(runs)");
  while (info.step()) table.insert(info.text(1));
  for (const auto* c : run_columns()) message.insert(c->name());
  EXPECT_EQ(table, message);  // the whole report is in run_reports, apart from the row
  Statement reports(store.database().handle(), "PRAGMA table_info(run_reports)");
  std::set<std::string> report_columns;
  while (reports.step()) report_columns.insert(reports.text(1));
  EXPECT_EQ(report_columns, (std::set<std::string>{"run_id", "report"}));
}

// A field added to RunSummary after a store was written: opening the store adds its column and
// fills it from each run's report (here j_c_cm_s, dropped to stand for a column not yet known).
TEST_F(RunStoreTest, ANewColumnIsAddedAndFilledFromTheReports) {
  {
    RunStore store(path_);
    auto r = report(0, 1, 1.1, 0.23);
    r.mutable_fit()->mutable_j_c_cm_s()->set_value(41.5);
    store.insert(r, "k", "ana");
    store.database().exec("ALTER TABLE runs DROP COLUMN j_c_cm_s");
  }
  RunStore again(path_);
  const auto rows = again.query({});
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_TRUE(rows[0].has_j_c_cm_s());
  EXPECT_EQ(rows[0].j_c_cm_s(), 41.5);
  EXPECT_EQ(rows[0].owner(), "ana");  // what only the store knew is kept
  EXPECT_EQ(rows[0].job_key(), "k");
}

TEST_F(RunStoreTest, RefusesAStoreFromANewerSiloflow) {
  { RunStore store(path_); }
  {
    Database db(path_);
    db.exec("PRAGMA user_version = 99");
  }
  try {
    RunStore store(path_);
    FAIL() << "no error";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos) << e.what();
  }
}

TEST_F(RunStoreTest, ARunRoundTripsWithItsReportAndItsRow) {
  RunStore store(path_);
  const auto id = insert(store, 30, 1.5, 1.15, 0.4);
  const auto got = store.get(id);
  ASSERT_TRUE(got);
  const auto& row = got->summary();
  EXPECT_EQ(row.run_id(), id);
  EXPECT_EQ(row.hopper_angle_deg(), 30);
  EXPECT_EQ(row.orifice_radius_cm(), 1.5);
  EXPECT_EQ(row.width_cm(), 10);
  EXPECT_EQ(row.bead_count(), 7979);
  EXPECT_EQ(row.seed(), 12345u);
  EXPECT_EQ(row.owner(), "ana");
  EXPECT_EQ(row.state(), "measured");
  EXPECT_EQ(row.blocks_measured(), 2);
  EXPECT_EQ(row.a(), 0.5);
  EXPECT_FALSE(row.has_b());  // a fit that was not made stays absent, not 0
  EXPECT_FALSE(row.created_at().empty());
  ASSERT_EQ(got->report().flow_rate().blocks_size(), 2);
  EXPECT_EQ(got->report().flow_rate().blocks(1).rate_beads_per_s(), 6800.0);
  EXPECT_EQ(got->report().fit().errors(0), "phi(x): too few frames");
  Statement bins(store.database().handle(), "SELECT count(*) FROM profile_bins WHERE run_id = ?1");
  bins.bind(1, id).step();
  EXPECT_EQ(bins.integer(0), 2);
  EXPECT_FALSE(store.get(id + 1));
}

// The row says whether the flow was steady, from the report's blocks (measure::flow_rate_drift):
// 8 blocks, the last 4 at 1.10 times the first 4's rate, plus or minus 1 %, drifted by +10 % with
// an error of under 1 %: not steady. Two blocks say nothing, and the row leaves all three unset.
TEST_F(RunStoreTest, TheRowSaysWhetherTheFlowWasSteady) {
  RunStore store(path_);
  v1::RunReport r = report(0, 1, 1.1, 0.23);
  auto* q = r.mutable_flow_rate();
  q->clear_blocks();
  for (int k = 0; k < 8; ++k) {
    auto* b = q->add_blocks();
    b->set_index(k);
    b->set_rate_beads_per_s((k < 4 ? 7000.0 : 7700.0) * (k % 2 ? 1.01 : 0.99));
  }
  const auto drifting = store.get(store.insert(r, "drifting", "ana"))->summary();
  ASSERT_TRUE(drifting.has_flow_rate_drift());
  EXPECT_NEAR(drifting.flow_rate_drift(), 0.10, 1e-12);
  EXPECT_GT(drifting.flow_rate_drift_error(), 0);
  EXPECT_LT(drifting.flow_rate_drift_error(), 0.01);
  EXPECT_FALSE(drifting.steady_flow());
  const auto short_run = store.get(insert(store, 0, 1, 1.1, 0.23))->summary();
  EXPECT_FALSE(short_run.has_flow_rate_drift());
  EXPECT_FALSE(short_run.has_flow_rate_drift_error());
  EXPECT_FALSE(short_run.has_steady_flow());
}

// A run whose blocks ran at 7000 beads/s for eight blocks and 6800 for eight more: std/√16 = 25.8
// beads/s takes them as independent, batches of 4 see the halves: the 13 batch means are 7000
// five times, 6950, 6900, 6850 and 6800 five times, and √(4 · 105 000 / (13 · 12)) = 51.89.
v1::RunReport run_of_two_halves(std::vector<double>& block_rates_beads_per_s) {
  v1::RunReport r;
  r.mutable_discharge()->set_ended_by("measured");
  auto* q = r.mutable_flow_rate();
  for (int k = 0; k < 16; ++k) {
    block_rates_beads_per_s.push_back(k < 8 ? 7000.0 : 6800.0);
    auto* b = q->add_blocks();
    b->set_index(k);
    b->set_rate_beads_per_s(block_rates_beads_per_s.back());
  }
  q->set_mean_beads_per_s(6900);
  q->set_sem_beads_per_s(25.8);  // std/√n, as a worker of an older build would send it
  return r;
}

// Whichever build measured a run, the store keeps its flow-rate error by this build's rule.
TEST_F(RunStoreTest, AnInsertedRunsFlowRateErrorIsTakenFromItsBlocks) {
  std::vector<double> rates;
  RunStore store(path_);
  const auto run = store.get(store.insert(run_of_two_halves(rates), "k", "ana"));
  ASSERT_TRUE(run);
  EXPECT_NEAR(run->summary().flow_rate_sem_beads_per_s(), 51.89, 0.005);
  EXPECT_DOUBLE_EQ(run->report().flow_rate().sem_beads_per_s(), measure::flow_rate_sem(rates));
}

// A store of schema 7 kept each run's flow-rate standard error as std/√n of its blocks; opened,
// every run's is taken again from its blocks in batches, in its row and in its report.
TEST_F(RunStoreTest, Schema8TakesTheFlowRatesStandardErrorFromBatchesOfBlocks) {
  std::vector<double> rates;
  v1::RunReport r = run_of_two_halves(rates);
  std::int64_t id = 0;
  {
    RunStore store(path_);
    id = store.insert(r, "k", "ana");
    // As schema 7 wrote it: std/√n in the row and in the report.
    Statement row(store.database().handle(),
                  "UPDATE runs SET flow_rate_sem_beads_per_s = 25.8 WHERE run_id = ?1");
    row.bind(1, id).run();
    Statement report(store.database().handle(),
                     "UPDATE run_reports SET report = ?1 WHERE run_id = ?2");
    report.bind_blob(1, r.SerializeAsString()).bind(2, id).run();
    store.database().exec("PRAGMA user_version = 7");
  }
  RunStore store(path_);
  EXPECT_EQ(store.schema_version(), kSchemaVersion);
  const auto run = store.get(id);
  ASSERT_TRUE(run);
  EXPECT_NEAR(run->summary().flow_rate_sem_beads_per_s(), 51.89, 0.005);
  EXPECT_DOUBLE_EQ(run->report().flow_rate().sem_beads_per_s(),
                   run->summary().flow_rate_sem_beads_per_s());
  EXPECT_EQ(run->summary().owner(), "ana");  // what only the store knew is kept
  EXPECT_EQ(run->summary().job_key(), "k");
}

TEST_F(RunStoreTest, QueriesByParametersTolerateFloatNoise) {
  RunStore store(path_);
  insert(store, 0, 1.0, 1.1, 0.23);
  insert(store, 0, 0.9999999, 1.1, 0.23);  // the same radius, written another way
  insert(store, 30, 1.5, 1.1, 0.23);
  insert(store, 0, 2.0, 1.2, 0.0);
  v1::QueryRunsRequest q;
  *q.mutable_orifice_radius_cm() = exactly(1.0);
  EXPECT_EQ(store.query(q).size(), 2u);
  q.Clear();
  q.mutable_orifice_radius_cm()->set_lo(1.0);
  q.mutable_orifice_radius_cm()->set_hi(2.0);
  *q.mutable_hopper_angle_deg() = exactly(0.0);
  EXPECT_EQ(store.query(q).size(), 3u);
  *q.mutable_gap_over_d() = exactly(1.2);
  *q.mutable_plate_friction() = exactly(0.0);
  ASSERT_EQ(store.query(q).size(), 1u);
  EXPECT_EQ(store.query(q)[0].orifice_radius_cm(), 2.0);
  q.Clear();
  q.set_state("clogged");
  EXPECT_TRUE(store.query(q).empty());
}

TEST_F(RunStoreTest, PagesInIdOrder) {
  RunStore store(path_);
  for (int i = 0; i < 5; ++i) insert(store, 0, 1.0 + 0.1 * i, 1.1, 0.23);
  v1::QueryRunsRequest q;
  q.set_page_size(2);
  std::string next;
  const auto first = store.query(q, &next);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(next, std::to_string(first.back().run_id()));  // a full page: there may be more
  q.set_page_token(next);
  const auto second = store.query(q, &next);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_GT(second.front().run_id(), first.back().run_id());
  q.set_page_token(next);
  EXPECT_EQ(store.query(q, &next).size(), 1u);
  EXPECT_EQ(next, "");  // the last page
  EXPECT_EQ(store.query_all({}).size(), 5u);
  q.set_page_token("x1");
  EXPECT_THROW(store.query(q), StoreError);
}

// The server's read pool (server/read_pool.h) reads on read-only connections beside the writer:
// each read sees the last commit, none can write, and a store that no writer has opened (so not
// migrated) is refused rather than read with the wrong columns.
TEST_F(RunStoreTest, AReaderSeesTheWritersCommitsAndCannotWrite) {
  RunStore writer(path_);
  RunStore reader(path_, Access::read_only);
  EXPECT_TRUE(reader.query_all({}).empty());
  const auto id = insert(writer, 0, 1.0, 1.1, 0.23);
  ASSERT_EQ(reader.query_all({}).size(), 1u);
  EXPECT_EQ(reader.get(id)->summary().orifice_radius_cm(), 1.0);
  try {
    insert(reader, 0, 2.0, 1.1, 0.23);
    FAIL() << "a read-only store took a write";
  } catch (const StoreError& e) {
    EXPECT_EQ(e.sqlite_code() & 0xff, SQLITE_READONLY) << e.what();
  }
  EXPECT_EQ(writer.run_count(), 1);
}

TEST_F(RunStoreTest, AReaderRefusesAStoreNoWriterHasOpened) {
  { Database blank(path_); }  // a file with no schema: user_version 0
  EXPECT_THROW(RunStore(path_, Access::read_only), StoreError);
  EXPECT_THROW(RunStore(path_ + ".missing", Access::read_only), StoreError);
}

// What a client is told of a store failure is SQLite's wording, never the file's path (the log
// has the path).
TEST_F(RunStoreTest, AStoreFailuresReasonDoesNotNameTheFile) {
  try {
    RunStore(path_ + ".missing", Access::read_only);
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos);
    EXPECT_EQ(e.reason().find(path_), std::string::npos) << e.reason();
    EXPECT_EQ(e.reason(), "unable to open database file");
  }
}

// A transaction inside another is a savepoint: rolled back alone, or undone with the outer one,
// so Synchronize makes one transaction of the queue's calls that hold their own.
TEST_F(RunStoreTest, ATransactionInsideAnotherIsASavepoint) {
  RunStore store(path_);
  auto& db = store.database();
  {
    Transaction outer(db);
    insert(store, 0, 1.0, 1.1, 0.23);  // RunStore::insert holds its own transaction
    {
      Transaction inner(db);
      insert(store, 0, 2.0, 1.1, 0.23);
    }  // not committed: only the inner insert is undone
    EXPECT_EQ(store.run_count(), 1);
    outer.commit();
  }
  EXPECT_EQ(store.run_count(), 1);
  {
    Transaction outer(db);
    insert(store, 0, 3.0, 1.1, 0.23);
  }  // the outer one not committed: the insert that committed inside it is undone too
  EXPECT_EQ(store.run_count(), 1);
}

// The web view's runs table: sorted by any column, paged by offset, with the count of all that
// match; a run with no value sorts last either way; a name that is not a column is refused.
TEST_F(RunStoreTest, SortsAndPagesBySomeColumn) {
  RunStore store(path_);
  for (double r : {1.5, 1.0, 2.0, 1.2}) insert(store, 0, r, 1.1, 0.23);
  insert(store, 30, 1.1, 1.1, 0.23);
  v1::QueryRunsRequest q;
  *q.mutable_hopper_angle_deg() = exactly(0);
  auto page = store.query_sorted(q, "orifice_radius_cm", false, 0, 3);
  EXPECT_EQ(page.total, 4);
  ASSERT_EQ(page.runs.size(), 3u);
  EXPECT_EQ(page.runs[0].orifice_radius_cm(), 1.0);
  EXPECT_EQ(page.runs[2].orifice_radius_cm(), 1.5);
  page = store.query_sorted(q, "orifice_radius_cm", true, 3, 3);
  ASSERT_EQ(page.runs.size(), 1u);
  EXPECT_EQ(page.runs[0].orifice_radius_cm(), 1.0);  // the last of the descending order
  EXPECT_THROW(store.query_sorted(q, "run_id; DROP TABLE runs", false, 0, 3), StoreError);
  EXPECT_THROW(store.query_sorted(q, "run_id", false, -1, 3), StoreError);
  EXPECT_EQ(store.run_count(), 5);
}

// A caller that needs a few fields of many runs (the cross-run fit) reads only those, and run_id.
TEST_F(RunStoreTest, ReadsOnlyTheFieldsAsked) {
  RunStore store(path_);
  for (double r : {1.5, 1.0}) insert(store, 0, r, 1.1, 0.23);
  const auto rows = store.query_all({}, {"orifice_radius_cm", "a"});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].run_id(), 2);
  EXPECT_EQ(rows[1].orifice_radius_cm(), 1.0);
  EXPECT_TRUE(rows[1].has_a());
  EXPECT_EQ(rows[1].owner(), "");  // not asked for
  EXPECT_FALSE(rows[1].has_flow_rate_mean_beads_per_s());
  EXPECT_EQ(store.query_all({}).at(1).owner(), "ana");  // all fields by default
  EXPECT_THROW(store.query_all({}, {"radius; DROP TABLE runs"}), StoreError);
}

// A store written by the schema-3 siloflow (its runs table and a report as it wrote them: JSON
// under the old names) opens as schema 4 with nothing lost.
TEST_F(RunStoreTest, MigratesASchema3StoreWithItsJsonReports) {
  {
    Database db(path_);
    db.exec(R"sql(
CREATE TABLE runs (id INTEGER PRIMARY KEY, job_key TEXT NOT NULL, created_at TEXT NOT NULL,
  owner TEXT NOT NULL, state TEXT NOT NULL, beta_deg REAL NOT NULL,
  orifice_radius_cm REAL NOT NULL, gap_over_d REAL NOT NULL, wall_friction REAL NOT NULL,
  width_cm REAL NOT NULL, bead_count INTEGER NOT NULL, seed INTEGER NOT NULL,
  engine_version TEXT NOT NULL, flow_rate_beads_per_s REAL, flow_rate_std_beads_per_s REAL,
  a REAL, b REAL, phi_c REAL, v_c_cm_s REAL, parameters_json TEXT NOT NULL,
  result_json TEXT NOT NULL);
CREATE INDEX runs_by_parameters ON runs (beta_deg, orifice_radius_cm, gap_over_d, wall_friction);
CREATE TABLE flow_blocks (run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  block INTEGER NOT NULL, t_start_s REAL NOT NULL, t_end_s REAL NOT NULL,
  rate_beads_per_s REAL NOT NULL, PRIMARY KEY (run_id, block));
CREATE TABLE profile_bins (run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  bin INTEGER NOT NULL, x_over_r REAL NOT NULL, x_cm REAL NOT NULL, phi REAL NOT NULL,
  vz_cm_s REAL NOT NULL, vx_cm_s REAL NOT NULL, count INTEGER NOT NULL,
  PRIMARY KEY (run_id, bin));
CREATE TABLE jobs (id INTEGER PRIMARY KEY, run_id INTEGER REFERENCES runs (id));
CREATE TABLE submissions (request_id TEXT PRIMARY KEY, job_id INTEGER NOT NULL REFERENCES jobs (id),
  owner TEXT NOT NULL, created_at TEXT NOT NULL);
INSERT INTO runs VALUES (7, 'k7', '2026-01-02T03:04:05Z', 'ana', 'measured', 30, 1.5, 1.1, 0.23,
  10, 7979, 12345, '0.1.0', 6996, 780, 0.41, 0.2, 0.65, 61.5, '{}', '{
  "engine_version": "0.1.0", "seed": 12345, "threads": 2,
  "parameters": {"width_cm": 10, "orifice_radius_cm": 1.5, "hopper_angle_deg": 30,
    "gap_over_d": 1.1, "gap_cm": 0.11, "plate_friction": 0.23, "diameter_cm": 0.1,
    "bead_count": 7979, "reinject": false, "time_step_s": 2e-6, "collision_time_s": 1.0013e-4,
    "fill_spacing_over_d": 1.01},
  "beads_initial": 7979,
  "settling": {"ended_by": "energy_threshold", "time_s": 0.4, "kinetic_energy_per_bead_erg": 1e-8},
  "discharge": {"ended_by": "measured", "time_s": 1.2, "crossings": 5600, "beads_above_exit": 2300,
    "beads_reinjected": 0, "clog_time_s": null},
  "flow_rate": {"mean_beads_per_s": 6996, "std_beads_per_s": 780, "sem_beads_per_s": 97.5,
    "mass_g_per_s": 27.5, "complete": true, "blocks": [7000, 6992],
    "block_windows_s": [[0.1, 0.1114], [0.1114, 0.1229]]},
  "profiles": {"x_over_r": [0], "x_cm": [0], "phi": [0.65], "vz_cm_s": [-61], "vx_cm_s": [0.1],
    "counts": [40], "frames": 90, "crossings_in_window": 40},
  "crossings": {"t_s": [0.1], "x_cm": [0.2], "vx_cm_s": [1], "vz_cm_s": [-60]},
  "fit": {"a": {"value": 0.41, "error": 0.02}, "b": {"value": 0.2, "error": 0.01},
    "phi_c": {"value": 0.65, "error": 0.01}, "v_c": {"value": 61.5, "error": 0.5},
    "j_c": {"value": 40, "error": 0.7}, "units": {"v_c": "cm/s"}, "errors": []},
  "fluctuations": {"samples": 40, "std_dvx_cm_s": 5, "std_dvz_cm_s": 4, "correlation": 0.02,
    "shapiro_wilk_dvx": {"w": 0.98, "p": 0.4, "n": 40},
    "shapiro_wilk_dvz": {"w": 0.97, "p": 0.3, "n": 40},
    "std_dvz_by_x": {"x_over_r": [0], "std_cm_s": [4]}},
  "snapshots_written": 0, "steps": 800000, "sim_time_s": 1.6, "wall_time_s": 30}');
INSERT INTO flow_blocks VALUES (7, 0, 0.1, 0.1114, 7000), (7, 1, 0.1114, 0.1229, 6992);
INSERT INTO jobs VALUES (1, 7);
INSERT INTO submissions VALUES ('r1', 1, 'ana', '2026-01-02T03:04:05Z'),
  ('r2', 1, 'ana', '2026-01-02T03:04:06Z'), ('r3', 1, 'ben', '2026-01-02T03:04:07Z');
PRAGMA user_version = 3;
)sql");
  }
  RunStore store(path_);
  EXPECT_EQ(store.schema_version(), kSchemaVersion);
  {
    // Schema 5 keeps one submission per owner and job: the first.
    Statement s(store.database().handle(),
                "SELECT group_concat(request_id) FROM (SELECT request_id FROM submissions "
                "ORDER BY request_id)");
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.text(0), "r1,r3");
  }
  {
    // ... and the R*Tree of the parameters holds the migrated run: a box query finds it.
    v1::QueryRunsRequest q;
    q.mutable_hopper_angle_deg()->set_lo(30);
    q.mutable_hopper_angle_deg()->set_hi(30);
    q.mutable_orifice_radius_cm()->set_lo(1.4);
    q.mutable_orifice_radius_cm()->set_hi(1.6);
    const auto found = store.query(q);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].run_id(), 7);
    q.mutable_orifice_radius_cm()->set_lo(1.51);  // just past it: not found
    EXPECT_TRUE(store.query(q).empty());
  }
  const auto run = store.get(7);
  ASSERT_TRUE(run);
  const auto& row = run->summary();
  EXPECT_EQ(row.job_key(), "k7");
  EXPECT_EQ(row.created_at(), "2026-01-02T03:04:05Z");
  EXPECT_EQ(row.hopper_angle_deg(), 30);
  EXPECT_EQ(row.plate_friction(), 0.23);
  EXPECT_EQ(row.flow_rate_mean_beads_per_s(), 6996);
  // A new column, filled from the report; then schema 8 takes it from the blocks (7000 and 6992:
  // std 5.66 beads/s, over √2).
  EXPECT_DOUBLE_EQ(row.flow_rate_sem_beads_per_s(), 4.0);
  EXPECT_EQ(row.diameter_cm(), 0.1);
  EXPECT_EQ(row.j_c_cm_s(), 40);
  const auto& r = run->report();
  EXPECT_EQ(r.parameters().bead_count(), 7979);
  EXPECT_EQ(r.derived().gap_cm(), 0.11);
  EXPECT_EQ(r.settling().ended_by(), "energy_threshold");
  EXPECT_FALSE(r.discharge().has_clog_time_s());
  ASSERT_EQ(r.flow_rate().blocks_size(), 2);
  EXPECT_EQ(r.flow_rate().blocks(1).t_start_s(), 0.1114);
  EXPECT_EQ(r.flow_rate().blocks(1).rate_beads_per_s(), 6992);
  EXPECT_EQ(r.fit().v_c_cm_s().value(), 61.5);
  EXPECT_EQ(r.profiles().crossings(), 40);
  EXPECT_EQ(r.fluctuations().std_dvz_cm_s_by_x(0), 4);
  v1::QueryRunsRequest q;
  *q.mutable_hopper_angle_deg() = exactly(30);
  EXPECT_EQ(store.query(q).size(), 1u);  // the renamed column is queried
  // The next run takes the next id; the job still points at its run.
  EXPECT_EQ(insert(store, 0, 1, 1.1, 0.23), 8);
  Statement job(store.database().handle(), "SELECT run_id FROM jobs WHERE id = 1");
  ASSERT_TRUE(job.step());
  EXPECT_EQ(job.integer(0), 7);
}

}  // namespace
}  // namespace siloflow::storage
