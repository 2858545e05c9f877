// A SQLite store's file of its own for the running test (the process and the test in its name,
// so parallel test processes never share one), and its removal with SQLite's WAL files.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace siloflow::testing {

inline std::string temp_store_path(const std::string& prefix) {
  const std::string path =
      (std::filesystem::temp_directory_path() /
       (prefix + std::to_string(::getpid()) + "_" +
        ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".sqlite"))
          .string();
  std::filesystem::remove(path);
  return path;
}

inline void remove_store_files(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
}

}  // namespace siloflow::testing
