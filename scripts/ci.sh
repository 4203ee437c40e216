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
passed=0
failed=0

run_ctest() {  # run_ctest DIR CTEST_ARGS...: runs ctest in DIR and adds its counts to the totals.
  local dir=$1 log rc=0
  shift
  log=$(mktemp)
  # A test that fails is run once more (a timing-sensitive cluster test on a loaded machine); both
  # runs are in the log, and one that fails twice fails the stage.
  (cd "$dir" && ctest --output-on-failure --repeat until-pass:2 -j "${HL_TEST_JOBS:-2}" "$@") 2>&1 |
    tee "$log" || rc=$?
  local line total bad
  line=$(grep -E 'tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -1 || true)
  total=$(sed -E 's/.* out of ([0-9]+).*/\1/' <<<"$line")
  bad=$(sed -E 's/.*passed, ([0-9]+) tests? failed.*/\1/' <<<"$line")
  rm -f "$log"
  if [ -z "$line" ] || [ "$total" -eq 0 ]; then
    echo "ci: ctest in $dir ran no test" >&2
    return 1
  fi
  passed=$((passed + total - bad))
  failed=$((failed + bad))
  return "$rc"
}

stage() {  # stage NAME COMMAND...: runs and times one stage; a failing stage fails CI.
  local name=$1 start end
  shift
  echo "=== stage $name: $*"
  start=$(date +%s)
  if ! "$@"; then
    end=$(date +%s)
    echo "=== stage $name FAILED after $((end - start)) s"
    printf '%s\n' "${summary[@]}"
    echo "tests: $passed passed, $((failed > 0 ? failed : 1)) failed"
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
  git ls-files '*.cc' '*.h' | xargs clang-format --dry-run --Werror && echo "format: clean"
}

tidy() {  # every C++ source of the project, so the verdict does not depend on the history
  scripts/tidy.sh "${HL_BUILD_DIR:-build}"
}

asan() {
  configure build-asan -DCMAKE_BUILD_TYPE=Debug -DHL_SANITIZE=address,undefined -DHL_WERROR=OFF \
    -DHL_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" || return 1
  ninja -C build-asan -j "$jobs" || return 1
  # detect_leaks: the suites must not leak. halt_on_error: the first report fails the test.
  ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    run_ctest build-asan --timeout 900 -LE '^hl_scale_test$'
}

tsan() {
  configure build-tsan -DCMAKE_BUILD_TYPE=Debug -DHL_SANITIZE=thread -DHL_WERROR=OFF \
    -DHL_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" || return 1
  ninja -C build-tsan -j "$jobs" hyperlayout hl_coordinator_test hl_worker_test hl_store_test \
    hl_cluster_test || return 1
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp" \
    HL_TEST_JOBS=1 run_ctest build-tsan --timeout 900 -L '^hl_(coordinator|worker|store|cluster)_test$'
}

for s in "${stages[@]}"; do
  case $s in
    deps) stage deps scripts/install-deps.sh ;;
    format) stage format format_check ;;
    build) stage build scripts/build.sh ;;
    test) stage test run_ctest "${HL_BUILD_DIR:-build}" --timeout 600 ;;
    tidy) stage tidy tidy ;;
    asan) stage asan asan ;;
    tsan) stage tsan tsan ;;
    *) echo "unknown stage '$s'" >&2; exit 2 ;;
  esac
done
echo "=== CI summary"
printf '%s\n' "${summary[@]}"
echo "tests: $passed passed, $failed failed"
