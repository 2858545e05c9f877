#include "server/auth.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace siloflow::server {

TokenTable TokenTable::load(const std::string& path) {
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
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": expected 'TOKEN USER ROLE', got '" + line + "'");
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
  const auto it = tokens_.find(token);
  if (it == tokens_.end()) return std::nullopt;
  return it->second;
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
