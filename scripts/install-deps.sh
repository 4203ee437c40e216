#!/usr/bin/env bash
# Installs every Debian 12 package that hyperlayout's build, tests, benchmarks and tools need.
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libgrpc++-dev libgrpc-dev protobuf-compiler protobuf-compiler-grpc libprotobuf-dev
  libabsl-dev libtbb-dev librocksdb-dev libssl-dev openssl
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  rapidjson-dev libcli11-dev libspdlog-dev libfmt-dev libgoogle-perftools-dev libboost-dev
  python3-grpcio python3-protobuf python3-grpc-tools python3-yaml iproute2
  libjs-three chromium
  clang libclang-rt-14-dev clang-format clang-tidy
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
