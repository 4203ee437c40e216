// The bounds every server is built with, seen from the network: the stream bound a connection is
// told in HTTP/2's settings, a connection that never finishes its handshake closed, and one left
// without calls closed.
#include "rpc/server_limits.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "rpc/health_service.h"

namespace hl::rpc {
namespace {

using Clock = std::chrono::steady_clock;

class ServerLimitsTest : public ::testing::Test {
 protected:
  void Start(const ServerLimits& limits) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    ServeHealth(builder, &health_);
    ApplyServerLimits(builder, "test", limits);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port_, 0);
  }
  void TearDown() override {
    if (fd_ >= 0) ::close(fd_);
    if (server_) server_->Shutdown();
  }

  // A plain TCP connection to the server.
  void Connect() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd_, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port_));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  }

  // Up to `n` bytes, waiting at most `timeout`: "" when none came, and `*closed` when the server
  // closed the connection.
  std::string Read(size_t n, std::chrono::milliseconds timeout, bool* closed) {
    std::string got;
    const auto end = Clock::now() + timeout;
    *closed = false;
    while (got.size() < n && Clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
      if (::poll(&p, 1, static_cast<int>(left.count()) + 1) <= 0) break;
      char buf[4096];
      const ssize_t r = ::recv(fd_, buf, std::min(sizeof(buf), n - got.size()), 0);
      if (r <= 0) {
        *closed = true;
        break;
      }
      got.append(buf, static_cast<size_t>(r));
    }
    return got;
  }

  HealthService health_;  // outlives server_
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  int fd_ = -1;
};

TEST_F(ServerLimitsTest, TheStreamBoundIsAdvertisedInTheServersSettings) {
  ServerLimits limits;
  limits.max_streams_per_connection = 7;
  Start(limits);
  Connect();
  // HTTP/2's client preface, then an empty SETTINGS frame (RFC 9113, 3.4 and 6.5).
  const std::string preface = std::string("PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n") +
                              std::string("\x00\x00\x00\x04\x00\x00\x00\x00\x00", 9);
  ASSERT_EQ(::send(fd_, preface.data(), preface.size(), 0), static_cast<ssize_t>(preface.size()));
  // The server's first frame is its SETTINGS: 6-byte entries of a 16-bit id and a 32-bit value.
  bool closed = false;
  const std::string header = Read(9, std::chrono::seconds(5), &closed);
  ASSERT_EQ(header.size(), 9u);
  const auto byte = [](const std::string& s, size_t i) { return static_cast<uint8_t>(s[i]); };
  ASSERT_EQ(byte(header, 3), 0x4) << "the first frame is not SETTINGS";
  const size_t length =
      (size_t{byte(header, 0)} << 16) | (size_t{byte(header, 1)} << 8) | size_t{byte(header, 2)};
  const std::string payload = Read(length, std::chrono::seconds(5), &closed);
  ASSERT_EQ(payload.size(), length);
  int64_t max_streams = -1;
  for (size_t i = 0; i + 6 <= payload.size(); i += 6) {
    const int id = (byte(payload, i) << 8) | byte(payload, i + 1);
    const int64_t value = (int64_t{byte(payload, i + 2)} << 24) |
                          (int64_t{byte(payload, i + 3)} << 16) |
                          (int64_t{byte(payload, i + 4)} << 8) | int64_t{byte(payload, i + 5)};
    if (id == 0x3) max_streams = value;  // SETTINGS_MAX_CONCURRENT_STREAMS
  }
  EXPECT_EQ(max_streams, 7);
}

TEST_F(ServerLimitsTest, AConnectionThatNeverFinishesItsHandshakeIsClosed) {
  ServerLimits limits;
  limits.handshake_timeout = absl::Milliseconds(300);
  Start(limits);
  Connect();
  // Nothing is sent (the server's own settings are read and dropped). gRPC's default would hold
  // the connection for 120 s.
  const auto start = Clock::now();
  bool closed = false;
  Read(size_t{1} << 20, std::chrono::seconds(10), &closed);
  EXPECT_TRUE(closed);
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
}

TEST_F(ServerLimitsTest, AConnectionWithoutCallsIsClosedAfterTheIdleTimeout) {
  ServerLimits limits;
  limits.idle_timeout = absl::Milliseconds(300);
  Start(limits);
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port_), grpc::InsecureChannelCredentials());
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(stub->Check(&context, {}, &response).ok());
  ASSERT_EQ(channel->GetState(false), GRPC_CHANNEL_READY);
  // The server's GOAWAY takes the channel out of READY; without the bound it would stay.
  EXPECT_TRUE(channel->WaitForStateChange(
      GRPC_CHANNEL_READY, std::chrono::system_clock::now() + std::chrono::seconds(5)));
  EXPECT_NE(channel->GetState(false), GRPC_CHANNEL_READY);
}

}  // namespace
}  // namespace hl::rpc
