#include "rpc/auth.h"

#include <openssl/sha.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "spdlog/spdlog.h"

namespace hl::rpc {
namespace {

constexpr size_t kMinTokenChars = 16;
constexpr absl::string_view kHashPrefix = "sha256:";

int64_t ModificationTimeNs(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return -1;
  return static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
}

// The bearer token of a call, empty when it has none.
absl::string_view BearerToken(const grpc::ServerContext& context) {
  const auto& metadata = context.client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) return {};
  absl::string_view value(it->second.data(), it->second.size());
  if (value.size() < 7 || !absl::EqualsIgnoreCase(value.substr(0, 7), "bearer ")) return {};
  return absl::StripAsciiWhitespace(value.substr(7));
}

}  // namespace

absl::string_view RoleName(Role role) {
  switch (role) {
    case Role::kClient:
      return "client";
    case Role::kWorker:
      return "worker";
    case Role::kAdmin:
      return "admin";
  }
  return "unknown";
}

absl::StatusOr<Role> ParseRole(absl::string_view name) {
  for (Role r : {Role::kClient, Role::kWorker, Role::kAdmin}) {
    if (name == RoleName(r)) return r;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("role '", name, "': must be client, worker or admin"));
}

std::string Sha256Hex(absl::string_view data) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(data.data()), data.size(), digest);
  return absl::BytesToHexString(
      absl::string_view(reinterpret_cast<const char*>(digest), sizeof(digest)));
}

absl::StatusOr<TokenTable> TokenTable::Parse(absl::string_view text, absl::string_view file) {
  TokenTable table;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    if (size_t hash = line.find('#'); hash != absl::string_view::npos) line = line.substr(0, hash);
    std::vector<absl::string_view> fields =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (fields.empty()) continue;
    auto error = [&](absl::string_view what) {
      return absl::InvalidArgumentError(
          absl::StrCat("tokens file '", file, "' line ", line_number, ": ", what));
    };
    if (fields.size() != 3) return error("expected 'TOKEN PRINCIPAL ROLE'");
    absl::StatusOr<Role> role = ParseRole(fields[2]);
    if (!role.ok()) return error(role.status().message());
    std::string hash;
    if (absl::StartsWith(fields[0], kHashPrefix)) {
      hash = absl::AsciiStrToLower(fields[0].substr(kHashPrefix.size()));
      if (hash.size() != 64 ||
          !std::all_of(hash.begin(), hash.end(), [](char c) { return absl::ascii_isxdigit(c); })) {
        return error("a hashed token is 'sha256:' and 64 hex digits");
      }
    } else {
      if (fields[0].size() < kMinTokenChars) {
        return error(absl::StrCat("token of '", fields[1], "' is shorter than ", kMinTokenChars,
                                  " characters"));
      }
      hash = Sha256Hex(fields[0]);
    }
    Principal principal{std::string(fields[1]), *role};
    if (!table.by_hash_.emplace(std::move(hash), std::move(principal)).second) {
      return error("the same token appears twice");
    }
  }
  return table;
}

absl::StatusOr<TokenTable> TokenTable::Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("tokens file '", path, "': cannot be read"));
  std::ostringstream text;
  text << in.rdbuf();
  absl::StatusOr<TokenTable> table = Parse(text.str(), path);
  if (table.ok() && table->size() == 0) {
    return absl::InvalidArgumentError(absl::StrCat("tokens file '", path, "': no token"));
  }
  return table;
}

const Principal* TokenTable::Find(absl::string_view token) const {
  auto it = by_hash_.find(Sha256Hex(token));
  return it == by_hash_.end() ? nullptr : &it->second;
}

absl::StatusOr<std::shared_ptr<Authenticator>> Authenticator::Create(AuthOptions options) {
  std::shared_ptr<Authenticator> auth(new Authenticator(std::move(options)));
  if (auth->tokens_enabled()) {
    const int64_t mtime = ModificationTimeNs(auth->options_.tokens_file);
    absl::StatusOr<TokenTable> table = TokenTable::Read(auth->options_.tokens_file);
    if (!table.ok()) return table.status();
    hl::base::MutexLock lock(&auth->mu_);
    auth->table_ = std::make_shared<const TokenTable>(*std::move(table));
    auth->file_mtime_ns_ = mtime;
    auth->next_check_ = absl::Now() + auth->options_.reload_interval;
  }
  return auth;
}

std::shared_ptr<Authenticator> Authenticator::Open() {
  return std::shared_ptr<Authenticator>(new Authenticator(AuthOptions{}));
}

std::shared_ptr<const TokenTable> Authenticator::Table() const {
  hl::base::MutexLock lock(&mu_);
  const absl::Time now = absl::Now();
  if (now < next_check_) return table_;
  next_check_ = now + options_.reload_interval;
  const int64_t mtime = ModificationTimeNs(options_.tokens_file);
  if (mtime == file_mtime_ns_) return table_;
  absl::StatusOr<TokenTable> reread = TokenTable::Read(options_.tokens_file);
  if (!reread.ok()) {
    spdlog::error("{} (keeping the {} tokens read before)", reread.status().ToString(),
                  table_->size());
  } else {
    spdlog::info("tokens file '{}' reloaded: {} tokens", options_.tokens_file, reread->size());
    table_ = std::make_shared<const TokenTable>(*std::move(reread));
  }
  file_mtime_ns_ = mtime;
  return table_;
}

absl::StatusOr<Principal> Authenticator::Authorize(const grpc::ServerContext& context,
                                                   Roles allowed, bool needs_certificate) const {
  // Without tokens every caller is "local" with every role (a loopback-only server, or one
  // started with --insecure).
  Principal principal{"local", Role::kAdmin};
  if (tokens_enabled()) {
    const absl::string_view token = BearerToken(context);
    if (token.empty()) {
      return absl::UnauthenticatedError(
          "no token: send 'authorization: Bearer TOKEN' (hyperlayout: --token-file or "
          "HYPERLAYOUT_TOKEN)");
    }
    std::shared_ptr<const TokenTable> table = Table();
    const Principal* found = table->Find(token);
    if (found == nullptr) return absl::UnauthenticatedError("unknown token");
    principal = *found;
    if (!allowed.contains(principal.role)) {
      return absl::PermissionDeniedError(absl::StrCat("principal '", principal.name, "' (role ",
                                                      RoleName(principal.role),
                                                      ") may not call this method"));
    }
  }
  if (needs_certificate && options_.client_certificates) {
    std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
    if (!auth || !auth->IsPeerAuthenticated()) {
      return absl::PermissionDeniedError(absl::StrCat(
          "principal '", principal.name, "': this method needs a verified client certificate"));
    }
  }
  return principal;
}

}  // namespace hl::rpc
