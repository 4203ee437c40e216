#!/usr/bin/env bash
# Generates Python client stubs for hyperlayout's gRPC API with the tools Debian ships
# (python3-grpc-tools, run by /usr/bin/python3) into OUT (default: py/). Debian 12's protoc rejects
# proto3's explicit `optional`; the copies compiled here drop the word, which keeps the wire format
# (the same field numbers and types) and loses only has-presence for those fields in Python: an
# unset value reads as 0. Usage: scripts/python-stubs.sh [OUT]   then PYTHONPATH=OUT.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-py}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/hyperlayout/v1" "$out"
for proto in "$root"/proto/hyperlayout/v1/*.proto; do
  sed -E 's/(^|[[:space:]])optional[[:space:]]+/\1/' "$proto" >"$work/hyperlayout/v1/$(basename "$proto")"
done
/usr/bin/python3 -m grpc_tools.protoc -I "$work" --python_out "$out" --grpc_python_out "$out" \
  "$work"/hyperlayout/v1/*.proto
echo "python-stubs: $(find "$out" -name '*_pb2*.py' | wc -l) modules in $out (PYTHONPATH=$out)"
