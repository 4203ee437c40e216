// Who is calling: bearer tokens mapped to principals and roles, and the per-call check every
// handler of the project's servers makes before it does anything.
//
// A tokens file has one line per token, `TOKEN PRINCIPAL ROLE`; `#` starts a comment. TOKEN is the
// secret itself (at least 16 characters) or `sha256:` and the 64 hex digits of its SHA-256, so the
// file on the server need not hold the secrets. ROLE is `client`, `worker` or `admin`. Clients send
// `authorization: Bearer TOKEN`.
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "core/base/mutex.h"

namespace hl::rpc {

enum class Role : uint8_t { kClient = 1, kWorker = 2, kAdmin = 4 };

// A set of roles, as a bit mask of Role values.
class Roles {
 public:
  constexpr Roles(std::initializer_list<Role> roles) {
    for (Role r : roles) mask_ |= static_cast<uint8_t>(r);
  }
  constexpr bool contains(Role r) const { return (mask_ & static_cast<uint8_t>(r)) != 0; }

 private:
  uint8_t mask_ = 0;
};

absl::string_view RoleName(Role role);
[[nodiscard]] absl::StatusOr<Role> ParseRole(absl::string_view name);

struct Principal {
  std::string name;
  Role role = Role::kClient;
  bool admin() const { return role == Role::kAdmin; }
};

// SHA-256 of `data`, as 64 lowercase hex digits.
std::string Sha256Hex(absl::string_view data);

// A parsed tokens file: SHA-256 of the token -> principal. Immutable.
class TokenTable {
 public:
  // Parses the text of a tokens file; errors name `file` and the line.
  [[nodiscard]] static absl::StatusOr<TokenTable> Parse(absl::string_view text,
                                                        absl::string_view file);
  [[nodiscard]] static absl::StatusOr<TokenTable> Read(const std::string& path);

  // The principal of `token`, or nullptr.
  const Principal* Find(absl::string_view token) const;
  size_t size() const { return by_hash_.size(); }

 private:
  absl::flat_hash_map<std::string, Principal> by_hash_;
};

struct AuthOptions {
  // The tokens file; empty: no tokens, every caller is the principal "local" with the admin role
  // (only allowed on loopback, see transport.h).
  std::string tokens_file;
  // Callers of methods that require a client certificate (workers, prior writes) must present one
  // the server verified (mutual TLS is configured).
  bool client_certificates = false;
  // How often the tokens file is checked for changes (a changed file replaces the table; a file
  // that no longer parses keeps the old table and is logged).
  absl::Duration reload_interval = absl::Seconds(2);
};

// The check of a call. Thread-safe.
class Authenticator {
 public:
  // Reads the tokens file (an error names it and the line).
  [[nodiscard]] static absl::StatusOr<std::shared_ptr<Authenticator>> Create(AuthOptions options);
  // Everyone is "local" with the admin role (in-process servers, tests of other layers).
  static std::shared_ptr<Authenticator> Open();

  // The caller of `context`, if it may call a method open to `allowed`: UNAUTHENTICATED without a
  // known token, PERMISSION_DENIED for a role not in `allowed` or, when `needs_certificate` and
  // client certificates are configured, a caller without a verified certificate.
  [[nodiscard]] absl::StatusOr<Principal> Authorize(const grpc::ServerContext& context,
                                                    Roles allowed,
                                                    bool needs_certificate = false) const;

  bool tokens_enabled() const { return !options_.tokens_file.empty(); }

 private:
  explicit Authenticator(AuthOptions options) : options_(std::move(options)) {}
  std::shared_ptr<const TokenTable> Table() const;

  const AuthOptions options_;
  mutable hl::base::Mutex mu_;
  mutable std::shared_ptr<const TokenTable> table_ ABSL_GUARDED_BY(mu_);
  mutable absl::Time next_check_ ABSL_GUARDED_BY(mu_);
  mutable int64_t file_mtime_ns_ ABSL_GUARDED_BY(mu_) = 0;
};

// Roles of the project's methods.
inline constexpr Roles kClientCalls = {Role::kClient, Role::kAdmin};
inline constexpr Roles kWorkerStream = {Role::kWorker};               // takes tasks
inline constexpr Roles kPriorWrites = {Role::kWorker, Role::kAdmin};  // PutHyper
inline constexpr Roles kAnyRole = {Role::kClient, Role::kWorker, Role::kAdmin};

}  // namespace hl::rpc
