// The SQLite run store: schema and migrations, a run round-trips whole, and the (β, R, ε, μ_w)
// queries tolerate float noise.
#include "storage/run_store.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

namespace siloflow::storage {
namespace {

class RunStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("siloflow_store_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".sqlite"))
                .string();
    std::filesystem::remove(path_);
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  static RunRecord run(double beta, double radius, double gap, double mu_w) {
    RunRecord r;
    r.job_key = fingerprint(std::to_string(beta) + std::to_string(radius));
    r.owner = "ana";
    r.state = "measured";
    r.beta_deg = beta, r.orifice_radius_cm = radius, r.gap_over_d = gap, r.wall_friction = mu_w;
    r.width_cm = 10, r.bead_count = 7979, r.seed = 12345, r.engine_version = "0.1.0";
    r.flow_rate_beads_per_s = 6900.0, r.flow_rate_std_beads_per_s = 800.0;
    r.a = 0.5, r.v_c_cm_s = 60.0;
    r.parameters_json = R"({"orifice_radius_cm":1})";
    r.result_json = R"({"flow_rate":{}})";
    r.blocks = {{0, 0.07, 0.08, 7000.0}, {1, 0.08, 0.0912, 6800.0}};
    r.profile = {{-0.5, -0.5, 0.6, -40.0, 1.0, 12}, {0.5, 0.5, 0.62, -41.0, -1.0, 11}};
    return r;
  }
  std::string path_;
};

TEST_F(RunStoreTest, CreatesTheSchemaAndReopensWithoutMigratingTwice) {
  {
    RunStore store(path_);
    EXPECT_EQ(store.schema_version(), kSchemaVersion);
    store.insert(run(0, 1, 1.1, 0.23));
  }
  RunStore again(path_);
  EXPECT_EQ(again.schema_version(), kSchemaVersion);
  EXPECT_EQ(again.query({}).size(), 1u);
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

TEST_F(RunStoreTest, ARunRoundTripsWithItsBlocksAndProfile) {
  RunStore store(path_);
  const auto id = store.insert(run(30, 1.5, 1.15, 0.4));
  const auto got = store.get(id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->beta_deg, 30);
  EXPECT_EQ(got->orifice_radius_cm, 1.5);
  EXPECT_EQ(got->seed, 12345u);
  EXPECT_EQ(*got->a, 0.5);
  EXPECT_FALSE(got->b.has_value());  // a fit that was not made stays empty
  ASSERT_EQ(got->blocks.size(), 2u);
  EXPECT_EQ(got->blocks[1].rate_beads_per_s, 6800.0);
  ASSERT_EQ(got->profile.size(), 2u);
  EXPECT_EQ(got->profile[0].count, 12);
  EXPECT_FALSE(got->created_at.empty());
  EXPECT_FALSE(store.get(id + 1));
}

TEST_F(RunStoreTest, QueriesByParametersTolerateFloatNoise) {
  RunStore store(path_);
  store.insert(run(0, 1.0, 1.1, 0.23));
  store.insert(run(0, 0.9999999, 1.1, 0.23));  // the same radius, written another way
  store.insert(run(30, 1.5, 1.1, 0.23));
  store.insert(run(0, 2.0, 1.2, 0.0));
  RunQuery q;
  q.orifice_radius_cm = Range::exactly(1.0);
  EXPECT_EQ(store.query(q).size(), 2u);
  q = {};
  q.orifice_radius_cm = Range{1.0, 2.0};
  q.beta_deg = Range::exactly(0.0);
  EXPECT_EQ(store.query(q).size(), 3u);
  q.gap_over_d = Range::exactly(1.2);
  q.wall_friction = Range::exactly(0.0);
  ASSERT_EQ(store.query(q).size(), 1u);
  EXPECT_EQ(store.query(q)[0].orifice_radius_cm, 2.0);
  q = {};
  q.state = "clogged";
  EXPECT_TRUE(store.query(q).empty());
}

TEST_F(RunStoreTest, PagesInIdOrder) {
  RunStore store(path_);
  for (int i = 0; i < 5; ++i) store.insert(run(0, 1.0 + 0.1 * i, 1.1, 0.23));
  RunQuery q;
  q.limit = 2;
  const auto first = store.query(q);
  ASSERT_EQ(first.size(), 2u);
  q.after_id = first.back().id;
  const auto second = store.query(q);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_GT(second.front().id, first.back().id);
}

TEST(Fingerprint, IsStableAndDistinguishes) {
  EXPECT_EQ(fingerprint(""), "cbf29ce484222325");  // the FNV-1a offset basis
  EXPECT_NE(fingerprint("R=1"), fingerprint("R=1.5"));
}

}  // namespace
}  // namespace siloflow::storage
