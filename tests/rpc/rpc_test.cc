// rpc/: the tokens file, the loopback rule, client tokens, and the per-call check over a real
// loopback server (the prior store service on a memory store).
#include <grpcpp/grpcpp.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rpc/auth.h"
#include "rpc/status.h"
#include "rpc/transport.h"
#include "store/prior_store.h"
#include "store/store_service.h"
#include "tests/testing/scratch_dirs.h"

namespace hl::rpc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A file in the running test's scratch folder, removed with it when the test passes.
std::string TempFile(const std::string& name, const std::string& text) {
  const std::string path =
      (fs::path(testing::ScratchDir(absl::StrCat("rpc_", name))) / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  return path;
}

TEST(TokenTableTest, ParsesPlainAndHashedTokensAndComments) {
  absl::StatusOr<TokenTable> table = TokenTable::Parse(
      absl::StrCat("# comment\n\nplain-token-0123456789 alice client  # trailing\n",
                   "sha256:", Sha256Hex("hashed-token-012345"), " bob worker\n"),
      "tokens");
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->size(), 2u);
  const Principal* alice = table->Find("plain-token-0123456789");
  ASSERT_NE(alice, nullptr);
  EXPECT_EQ(alice->name, "alice");
  EXPECT_EQ(alice->role, Role::kClient);
  const Principal* bob = table->Find("hashed-token-012345");
  ASSERT_NE(bob, nullptr);
  EXPECT_EQ(bob->role, Role::kWorker);
  EXPECT_EQ(table->Find("plain-token-012345678"), nullptr);
  EXPECT_EQ(table->Find(""), nullptr);
}

TEST(TokenTableTest, ErrorsNameTheFileAndTheLine) {
  struct Case {
    std::string text;
    std::string expect;
  };
  for (const Case& c : std::vector<Case>{
           {"ok-token-0123456789 a client\nshort b client\n", "line 2"},
           {"ok-token-0123456789 a superuser\n", "role 'superuser'"},
           {"ok-token-0123456789 a\n", "TOKEN PRINCIPAL ROLE"},
           {"sha256:abc a client\n", "64 hex digits"},
           {"ok-token-0123456789 a client\nok-token-0123456789 b admin\n", "twice"},
       }) {
    absl::StatusOr<TokenTable> table = TokenTable::Parse(c.text, "/etc/hl/tokens");
    ASSERT_FALSE(table.ok()) << c.text;
    EXPECT_EQ(table.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(table.status().message(), HasSubstr("/etc/hl/tokens"));
    EXPECT_THAT(table.status().message(), HasSubstr(c.expect));
  }
  EXPECT_THAT(TokenTable::Read("/no/such/tokens").status().message(), HasSubstr("/no/such/tokens"));
  EXPECT_THAT(TokenTable::Read(TempFile("empty", "# none\n")).status().message(),
              HasSubstr("no token"));
}

TEST(TransportTest, LoopbackAddresses) {
  for (const char* a : {"127.0.0.1:7070", "127.1.2.3:0", "localhost:1", "[::1]:7070",
                        "unix:/tmp/hl.sock", "dns:///localhost:80"}) {
    EXPECT_TRUE(IsLoopback(a)) << a;
  }
  for (const char* a : {"0.0.0.0:7070", "[::]:7070", "10.0.0.1:7070", "coordinator:7070",
                        "128.0.0.1:1", "127.0.0.1.example.com:1"}) {
    EXPECT_FALSE(IsLoopback(a)) << a;
  }
}

TEST(TransportTest, NonLoopbackServersNeedTlsAndTokensOrInsecure) {
  EXPECT_TRUE(MakeServerTransport({}, "127.0.0.1:0").ok());
  absl::StatusOr<ServerTransport> plain = MakeServerTransport({}, "0.0.0.0:7070");
  ASSERT_FALSE(plain.ok());
  EXPECT_THAT(plain.status().message(), HasSubstr("--insecure"));
  TransportOptions insecure;
  insecure.insecure = true;
  EXPECT_TRUE(MakeServerTransport(insecure, "0.0.0.0:7070").ok());
  TransportOptions half;
  half.tls_cert = "/x.pem";
  EXPECT_THAT(MakeServerTransport(half, "127.0.0.1:0").status().message(), HasSubstr("--tls-key"));
  TransportOptions missing;
  missing.tls_cert = "/no/such/cert.pem";
  missing.tls_key = "/no/such/key.pem";
  EXPECT_THAT(MakeServerTransport(missing, "127.0.0.1:0").status().message(),
              HasSubstr("--tls-cert '/no/such/cert.pem'"));
  TransportOptions not_pem;
  not_pem.tls_ca = TempFile("not.pem", "hello");
  EXPECT_THAT(MakeChannel("127.0.0.1:1", not_pem).status().message(), HasSubstr("not a PEM"));
}

TEST(TransportTest, ClientTokenFromFileOrEnvironment) {
  EXPECT_EQ(*ReadClientToken(TempFile("token", "  secret-value \nignored\n")), "secret-value");
  EXPECT_THAT(ReadClientToken("/no/such/token").status().message(),
              HasSubstr("--token-file '/no/such/token'"));
  setenv("HYPERLAYOUT_TOKEN", "from-env", 1);
  EXPECT_EQ(*ReadClientToken(""), "from-env");
  unsetenv("HYPERLAYOUT_TOKEN");
  EXPECT_EQ(*ReadClientToken(""), "");
}

// The prior store service on loopback with tokens: each caller gets the code its token earns, and
// a changed tokens file is picked up without a restart.
TEST(AuthenticatorTest, EveryCallIsCheckedAndTheTokensFileIsReloaded) {
  const std::string tokens = TempFile(
      "tokens", "client-token-0123456789 alice client\nworker-token-0123456789 w worker\n");
  AuthOptions options;
  options.tokens_file = tokens;
  options.reload_interval = absl::Milliseconds(10);
  absl::StatusOr<std::shared_ptr<Authenticator>> auth = Authenticator::Create(options);
  ASSERT_TRUE(auth.ok()) << auth.status();
  std::unique_ptr<store::PriorStore> prior_store = store::NewMemoryStore();
  store::StoreServiceImpl service(prior_store.get(), *auth);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", MakeServerTransport({}, "127.0.0.1:0")->credentials,
                           &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_GT(port, 0);

  auto call = [&](const std::string& token, bool put) {
    TransportOptions client;
    client.token = token;
    auto stub = hyperlayout::v1::PriorStoreService::NewStub(
        *MakeChannel(absl::StrCat("127.0.0.1:", port), client));
    grpc::ClientContext context;
    if (put) {
      hyperlayout::v1::PutHyperRequest request;
      hyperlayout::v1::PutHyperResponse response;
      return stub->PutHyper(&context, request, &response).error_code();
    }
    hyperlayout::v1::StoreInfo info;
    return stub->GetInfo(&context, hyperlayout::v1::GetInfoRequest(), &info).error_code();
  };
  EXPECT_EQ(call("", false), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call("wrong-token-0123456789", false), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call("client-token-0123456789", false), grpc::StatusCode::OK);
  EXPECT_EQ(call("client-token-0123456789", true), grpc::StatusCode::PERMISSION_DENIED);
  // The worker passes the check (the empty relation is then refused by the store itself).
  EXPECT_NE(call("worker-token-0123456789", true), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(call("worker-token-0123456789", true), grpc::StatusCode::UNAUTHENTICATED);

  // Alice's token is revoked and a new one issued.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a different modification time
  std::ofstream(tokens, std::ios::trunc) << "new-client-token-0123456 alice client\n";
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(call("client-token-0123456789", false), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call("new-client-token-0123456", false), grpc::StatusCode::OK);
  // A broken file keeps the tokens read before.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::ofstream(tokens, std::ios::trunc) << "broken\n";
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(call("new-client-token-0123456", false), grpc::StatusCode::OK);
  server->Shutdown();
}

}  // namespace
}  // namespace hl::rpc
