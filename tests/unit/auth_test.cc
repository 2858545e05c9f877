// The tokens file: a file every user may read is refused with the chmod that fixes it, a
// malformed line is named by its number and never echoed (it holds a token), and lookups find
// exactly the stored tokens.
#include "server/auth.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace siloflow::server {
namespace {

namespace fs = std::filesystem;

class Tokens : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("siloflow_tokens_" + std::to_string(::getpid()));
  }
  void TearDown() override { fs::remove(path_); }
  void write(const std::string& text, fs::perms perms) {
    std::ofstream(path_) << text;
    fs::permissions(path_, perms);
  }
  std::string error_of_load() {
    try {
      TokenTable::load(path_.string());
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  fs::path path_;
};

constexpr auto kPrivate = fs::perms::owner_read | fs::perms::owner_write;

TEST_F(Tokens, AFileEveryUserMayReadIsRefusedWithTheFix) {
  write("s3cret ana user\n", kPrivate | fs::perms::group_read | fs::perms::others_read);
  const auto error = error_of_load();
  EXPECT_NE(error.find("readable by every user (mode 0644)"), std::string::npos) << error;
  EXPECT_NE(error.find("chmod 600 " + path_.string()), std::string::npos) << error;
  write("s3cret ana user\n", kPrivate | fs::perms::group_read);  // a group, as ssh allows
  EXPECT_EQ(error_of_load(), "");
}

TEST_F(Tokens, AMalformedLineIsNamedNotEchoed) {
  write("# TOKEN USER ROLE\nok-token ana user\nleaked-token-value ben\n", kPrivate);
  const auto error = error_of_load();
  EXPECT_NE(error.find(":3: expected three words"), std::string::npos) << error;
  EXPECT_EQ(error.find("leaked-token-value"), std::string::npos) << error;
}

TEST_F(Tokens, LookupFindsOnlyTheStoredTokens) {
  write("tok-ana ana user\ntok-root root admin\n", kPrivate);
  const auto table = TokenTable::load(path_.string());
  ASSERT_TRUE(table.find("tok-ana"));
  EXPECT_EQ(table.find("tok-ana")->user, "ana");
  EXPECT_EQ(table.find("tok-root")->role, Role::kAdmin);
  for (const char* guess : {"", "tok-an", "tok-anaa", "tok-anb", "TOK-ANA"}) {
    EXPECT_FALSE(table.find(guess)) << guess;
  }
}

}  // namespace
}  // namespace siloflow::server
