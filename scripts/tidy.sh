#!/usr/bin/env bash
# clang-tidy (.clang-tidy's checks) over the project's sources, using BUILD_DIR's compile database.
# Usage: scripts/tidy.sh BUILD_DIR [FILE...] (default: every .cc file of the project).
# -Wno-sign-conversion: clang's -Wconversion also means -Wsign-conversion, GCC's (the build's) not.
# -Wno-ambiguous-reversed-operator: RapidJSON's member iterators, under clang's C++20 rules.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:?usage: scripts/tidy.sh BUILD_DIR [FILE...]}
shift
[ -f "$build_dir/compile_commands.json" ] || { echo "tidy: no $build_dir/compile_commands.json" >&2; exit 2; }
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t files < <(git ls-files 'core/*.cc' 'rpc/*.cc' 'store/*.cc' 'codec/*.cc' 'pipeline/*.cc' 'coordinator/*.cc' 'worker/*.cc' 'cli/*.cc')
fi
tidy=$(command -v clang-tidy-14 || command -v clang-tidy)
printf '%s\n' "${files[@]}" | xargs -P "${HL_JOBS:-$(nproc)}" -n 4 \
  "$tidy" -p "$build_dir" --quiet --warnings-as-errors='*' --extra-arg=-Wno-sign-conversion \
  --extra-arg=-Wno-ambiguous-reversed-operator
echo "tidy: ${#files[@]} files clean"
