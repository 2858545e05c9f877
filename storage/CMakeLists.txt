# The SQLite run store and job queue, shared by the embedded run, the server and the CLI.
find_package(SQLite3 REQUIRED)
add_library(siloflow_storage
  sqlite_db.cc
  run_store.cc
  job_queue.cc
)
target_include_directories(siloflow_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(siloflow_storage PUBLIC SQLite::SQLite3)
siloflow_warnings(siloflow_storage)
