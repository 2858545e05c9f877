#include "server/auth.h"

#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace siloflow::server {

namespace {

// Whether a and b are equal, in a time that depends on b's length only (b: the stored token), so
// that a caller cannot learn a token byte by byte from how long a refusal takes.
bool equal_in_constant_time(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() != b.size();
  for (std::size_t i = 0; i < b.size(); ++i) {
    diff |= static_cast<unsigned char>((i < a.size() ? a[i] : 0) ^ b[i]);
  }
  return diff == 0;
}

}  // namespace

TokenTable TokenTable::load(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error("cannot read the tokens file " + path);
  // As ssh does with a private key: a tokens file anyone on the machine can read is refused.
  if (st.st_mode & (S_IROTH | S_IWOTH)) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw std::runtime_error("the tokens file " + path + " is readable by every user (mode " +
                             mode + "); make it private: chmod 600 " + path);
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the tokens file " + path);
  TokenTable t;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string token, user, role, extra;
    if (!(words >> token)) continue;
    if (!(words >> user >> role) || (words >> extra)) {
      // The line holds a token: name its number, never its text.
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": expected three words, TOKEN USER ROLE");
    }
    Role r;
    if (role == "user") {
      r = Role::kUser;
    } else if (role == "admin") {
      r = Role::kAdmin;
    } else if (role == "worker") {
      r = Role::kWorker;
    } else {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": role '" + role +
                               "' is not user, admin or worker");
    }
    t.tokens_[token] = {user, r};
  }
  return t;
}

std::optional<Identity> TokenTable::find(const std::string& token) const {
  // Every stored token is compared, in constant time each: no early exit tells how close a guess
  // came.
  std::optional<Identity> found;
  for (const auto& [stored, identity] : tokens_) {
    if (equal_in_constant_time(token, stored)) found = identity;
  }
  return found;
}

std::optional<std::string> TokenTable::any_token_of(Role role) const {
  for (const auto& [token, identity] : tokens_) {
    if (identity.role == role) return token;
  }
  return std::nullopt;
}

AuthResult authorize(const TokenTable& tokens, const grpc::CallbackServerContext* context,
                     bool worker_call) {
  const auto& metadata = context->client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return {std::nullopt, grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                                       "no bearer token: set SILOFLOW_TOKEN or --token")};
  }
  const std::string value(it->second.data(), it->second.size());
  const std::string prefix = "Bearer ";
  const auto identity =
      value.rfind(prefix, 0) == 0 ? tokens.find(value.substr(prefix.size())) : std::nullopt;
  if (!identity) {
    return {std::nullopt,
            grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "the bearer token is not known")};
  }
  const bool is_worker = identity->role == Role::kWorker;
  if (is_worker != worker_call) {
    return {std::nullopt, grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                                       worker_call ? "only worker tokens may call the worker API"
                                                   : "worker tokens may not call the client API")};
  }
  return {identity, grpc::Status::OK};
}

}  // namespace siloflow::server
