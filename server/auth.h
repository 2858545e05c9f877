// Bearer tokens from a tokens file: one `TOKEN USER ROLE` per line, ROLE one of user, admin,
// worker; `#` starts a comment. Users (and admins) call the client API, workers the worker API.
#pragma once

#include <grpcpp/grpcpp.h>

#include <map>
#include <optional>
#include <string>

namespace siloflow::server {

enum class Role { kUser, kAdmin, kWorker };

struct Identity {
  std::string user;
  Role role;
};

class TokenTable {
 public:
  // Throws std::runtime_error naming the file and the line (never its text: it holds a token) of
  // a malformed entry, and for a file every user may read (with the chmod that fixes it).
  static TokenTable load(const std::string& path);
  // Compares with every stored token in constant time each.
  std::optional<Identity> find(const std::string& token) const;
  std::size_t size() const { return tokens_.size(); }
  // Some token of this role (for the local workers siloflowd starts itself).
  std::optional<std::string> any_token_of(Role role) const;

 private:
  std::map<std::string, Identity> tokens_;
};

// The caller's identity, or the status to refuse it with: UNAUTHENTICATED without a valid bearer
// token, PERMISSION_DENIED when its role may not make this call.
struct AuthResult {
  std::optional<Identity> identity;
  grpc::Status status;
};
AuthResult authorize(const TokenTable& tokens, const grpc::CallbackServerContext* context,
                     bool worker_call);

}  // namespace siloflow::server
