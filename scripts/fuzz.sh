#!/usr/bin/env bash
# Runs one libFuzzer target (tests/fuzz/TARGET.cc) for SECONDS seconds.
# Usage: scripts/fuzz.sh TARGET SECONDS [extra libFuzzer flags...]
#   e.g. scripts/fuzz.sh sk_scene_fuzz 300
# Configures a clang build with -DHL_FUZZ=ON in ${HL_FUZZ_BUILD_DIR:-build-fuzz}/ (Ninja, ccache),
# builds TARGET, and fuzzes a copy of tests/fuzz/corpus/TARGET/ in build-fuzz/fuzz-work/TARGET/corpus
# (new inputs land there, never in the repository; later runs go on from it), with
# tests/fuzz/json.dict for the JSON readers. Crashes, leaks and timeouts are saved in
# build-fuzz/fuzz-work/TARGET/crashes/ (add them to tests/fuzz/corpus/TARGET/ once fixed).
# Prints execs/s and coverage (cov/ft) at the end; exits non-zero when the fuzzer found something.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
  echo "usage: $0 TARGET SECONDS [libFuzzer flags...]" >&2
  echo "targets: $(cd tests/fuzz && ls *_fuzz.cc | sed 's/\.cc$//' | tr '\n' ' ')" >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
if [ ! -f "tests/fuzz/$target.cc" ]; then
  echo "fuzz.sh: no target tests/fuzz/$target.cc" >&2
  exit 2
fi
build_dir=${HL_FUZZ_BUILD_DIR:-build-fuzz}
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DHL_FUZZ=ON -DHL_BUILD_BENCH=OFF \
    -DHL_WERROR=OFF
fi
ninja -C "$build_dir" -j "${HL_JOBS:-$(nproc)}" "$target"

work="$build_dir/fuzz-work/$target"
mkdir -p "$work/corpus" "$work/crashes"
cp -n "tests/fuzz/corpus/$target/"* "$work/corpus/" 2>/dev/null || true
args=(-max_total_time="$seconds" -max_len=8192 -print_final_stats=1 -timeout=10 -rss_limit_mb=2048
      -artifact_prefix="$work/crashes/")
case "$target" in
  sk_scene_fuzz | sk_room_fuzz | front_house_fuzz | model_info_fuzz | catalog_fuzz | \
    reference_priors_fuzz)
    args+=(-dict=tests/fuzz/json.dict) ;;
esac
log="$work/last-run.log"
set +e
ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}" \
UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/fuzz/ubsan.supp}" \
  "$build_dir/tests/fuzz/$target" "${args[@]}" "$@" "$work/corpus" 2>&1 | tee "$log" \
  | grep -a -v '^#[0-9]*.*\(NEW\|REDUCE\)'
status=${PIPESTATUS[0]}
set -e
echo "---- $target, ${seconds}s"
grep -a -E '^#[0-9]+[[:space:]]+DONE|stat::average_exec_per_sec|stat::number_of_executed_units|stat::peak_rss_mb' "$log" || true
last=$(grep -a -E '^#[0-9]+[[:space:]]' "$log" | tail -1 || true)
echo "final: $last"
echo "corpus: $(ls "$work/corpus" | wc -l) inputs in $work/corpus"
if ls "$work/crashes/"* >/dev/null 2>&1; then
  echo "findings: $(ls "$work/crashes")"
fi
exit "$status"
