# The SQLite run store and job queue, shared by the embedded run, the server and the CLI. Rows and
# reports are the API's messages (RunSummary, RunReport), so the store has one name per column.
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
add_library(siloflow_storage
  sqlite_db.cc
  run_columns.cc
  run_row.cc
  run_store.cc
  job_state.cc
  job_queue.cc
)
target_include_directories(siloflow_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(siloflow_storage PUBLIC siloflow_proto SQLite::SQLite3
  PRIVATE siloflow_measure nlohmann_json::nlohmann_json)
siloflow_warnings(siloflow_storage)
