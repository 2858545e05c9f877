// The run store: every finished run with every parameter, indexed by (β, R, ε, μ_w), its flow-rate
// blocks and exit-line profiles, in one SQLite file (WAL). The schema carries a version and
// migrates itself forward when the store is opened.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "siloflow/v1/siloflow.pb.h"
#include "storage/run_columns.h"
#include "storage/sqlite_db.h"

namespace siloflow::storage {

inline constexpr int kSchemaVersion = 8;

class RunStore {
 public:
  // read_write opens the store (creating it) and migrates its schema forward. read_only opens
  // one that a writer has opened (and so migrated) to read beside it, every write through it
  // failing; it throws StoreError when the schema is not this build's.
  explicit RunStore(const std::string& path, Access access = Access::read_write);

  // One transaction: the run's row (derived from its report, storage/run_row.h), its flow-rate
  // blocks and profile bins, and the report itself. Returns the new run_id.
  std::int64_t insert(const v1::RunReport& report, const std::string& job_key,
                      const std::string& owner);
  // The same inside a transaction the caller holds.
  std::int64_t insert_within(const v1::RunReport& report, const std::string& job_key,
                             const std::string& owner);
  // One page of the rows that match the request's ranges (matched with a tolerance for float
  // noise: 1e-6 relative, 1e-9 absolute) and filters, in run_id order. The page token is the
  // last run_id of the previous page; page_size is at most 1000 (0: 1000). `next_page_token`
  // gets the token of the next page, empty after the last.
  std::vector<v1::RunSummary> query(const v1::QueryRunsRequest& request,
                                    std::string* next_page_token = nullptr);
  // Every page of it. `fields` names the RunSummary fields to read (run_id always is; empty: all):
  // a caller that needs a few numbers of many runs, like the cross-run fit, reads only those.
  std::vector<v1::RunSummary> query_all(v1::QueryRunsRequest request,
                                        const std::vector<std::string>& fields = {});
  // The same selection (its page token and size ignored) sorted by one of the runs' columns
  // (RunSummary's field names), `limit` rows (1 to 1000) from `offset`, with how many match in
  // all: what a table in a page sorts and pages by. Throws StoreError naming a column that is
  // not one.
  struct SortedPage {
    std::vector<v1::RunSummary> runs;
    std::int64_t total = 0;
  };
  SortedPage query_sorted(const v1::QueryRunsRequest& request, const std::string& column,
                          bool descending, std::int64_t offset, int limit);
  std::optional<v1::RunResult> get(std::int64_t run_id);
  // The newest run stored under a job key (the same work: wire/job_key.h), if any.
  std::optional<std::int64_t> newest_run_with_key(const std::string& job_key);
  int schema_version();
  std::int64_t run_count();
  // Writes one row of the store's own (table store_probe), so that a full disk or a read-only
  // file shows before a finished run meets it. Throws StoreError when the write fails.
  void probe_write();
  const std::string& path() const { return db_.path(); }
  Database& database() { return db_; }

 private:
  struct Selection;
  static Selection select(const v1::QueryRunsRequest& request);
  std::vector<v1::RunSummary> query_page(const v1::QueryRunsRequest& request,
                                         const std::vector<Column>& columns,
                                         std::string* next_page_token);
  void migrate();
  void move_reports_into_messages();  // schema 3 → 4
  void take_flow_rate_errors();       // schema 7 → 8
  // Every row derived again from its report, keeping what only the store knows: run_id, job_key,
  // owner, created_at. `read_report` reads the report from the last column of
  // "SELECT <run columns>, <report_from>"; `write_report`, if given, stores the report read.
  using ReportReader = std::function<v1::RunReport(const Statement&, int column)>;
  using ReportWriter = std::function<void(std::int64_t run_id, const v1::RunReport&)>;
  void rederive_rows(const std::string& report_from, const ReportReader& read_report,
                     const ReportWriter& write_report = nullptr);
  Database db_;
};

inline constexpr int kMaxPageSize = 1000;

// Now, UTC, ISO 8601 to the second.
std::string utc_now();

// The per-user default location: $XDG_DATA_HOME/siloflow/runs.sqlite, else
// ~/.local/share/siloflow/runs.sqlite. Creates the folder.
std::string default_store_path();

}  // namespace siloflow::storage
