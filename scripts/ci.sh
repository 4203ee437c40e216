#!/usr/bin/env bash
# Every CI stage, timed. Usage: scripts/ci.sh [STAGE...]; stages: deps format build test tidy asan
# tsan (default: all, in that order). Each sanitizer stage builds into its own folder
# (build-asan/, build-tsan/); ccache is shared.
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(deps format build test tidy asan tsan)
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR=1
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-8G}"
jobs=${HL_JOBS:-$(nproc)}
summary=()

stage() {  # stage NAME COMMAND...: runs and times one stage; a failing stage fails CI.
  local name=$1 start end
  shift
  echo "=== stage $name: $*"
  start=$(date +%s)
  if ! "$@"; then
    end=$(date +%s)
    echo "=== stage $name FAILED after $((end - start)) s"
    printf '%s\n' "${summary[@]}"
    exit 1
  fi
  end=$(date +%s)
  summary+=("stage $(printf '%-7s' "$name") $((end - start)) s")
  echo "=== stage $name passed in $((end - start)) s"
}

configure() {  # configure DIR CMAKE_ARGS...
  local dir=$1
  shift
  [ -f "$dir/build.ninja" ] || cmake -S . -B "$dir" -G Ninja "$@"
}

format_check() {
  git ls-files '*.cc' '*.h' | xargs clang-format --dry-run --Werror
}

tidy() {
  scripts/tidy.sh build
}

asan() {
  configure build-asan -DCMAKE_BUILD_TYPE=Debug -DHL_SANITIZE=address,undefined -DHL_WERROR=ON \
    -DHL_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1"
  ninja -C build-asan -j "$jobs"
  # detect_leaks: the suites must not leak. halt_on_error: the first report fails the test.
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure --timeout 900 -j "${HL_TEST_JOBS:-2}")
}

tsan() {
  configure build-tsan -DCMAKE_BUILD_TYPE=Debug -DHL_SANITIZE=thread -DHL_WERROR=ON \
    -DHL_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1"
  ninja -C build-tsan -j "$jobs" hyperlayout hl_coordinator_test hl_worker_test hl_store_test \
    hl_cluster_test
  (cd build-tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/../scripts/tsan.supp" \
    ctest --output-on-failure --timeout 900 -j "${HL_TEST_JOBS:-2}" \
    -L '^hl_(coordinator|worker|store|cluster)_test$')
}

for s in "${stages[@]}"; do
  case $s in
    deps) stage deps scripts/install-deps.sh ;;
    format) stage format format_check ;;
    build) stage build env HL_CMAKE_ARGS="-DHL_WERROR=ON" scripts/build.sh ;;
    test) stage test bash -c 'cd "${HL_BUILD_DIR:-build}" && ctest --output-on-failure --timeout 600 -j "${HL_TEST_JOBS:-2}"' ;;
    tidy) stage tidy tidy ;;
    asan) stage asan asan ;;
    tsan) stage tsan tsan ;;
    *) echo "unknown stage '$s'" >&2; exit 2 ;;
  esac
done
echo "=== CI summary"
printf '%s\n' "${summary[@]}"
