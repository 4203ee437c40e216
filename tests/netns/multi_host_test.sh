#!/usr/bin/env bash
# A cluster spread over hosts: the store, the coordinator, two workers and the client each run in a
# network namespace of their own, joined by a bridge, over TLS (certificates naming the hosts' IP
# addresses) with tokens. Mid-job, worker 1's host vanishes without a FIN: the coordinator must
# notice the silence by heartbeat and give worker 1's shards to worker 2. Every room must come back
# exactly once, with the layout that a single-process `hyperlayout layout` of the same rooms, store
# and seed makes.
#
# Usage: tests/netns/multi_host_test.sh HYPERLAYOUT_BINARY (as root, with iproute2 and openssl).
# Nothing is made in the root namespace: every interface lives in the test's namespaces, which are
# named after this script's pid, so concurrent runs do not meet. Scratch files are kept on failure.
set -euo pipefail

binary=${1:?usage: multi_host_test.sh HYPERLAYOUT_BINARY}
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
rooms=400      # rooms submitted (the whole corpus)
tear_after=12  # results received before worker 1's host goes
seed=7

fail() {
  echo "multi_host_test: FAIL: $*" >&2
  exit 1
}

[ "$(id -u)" -eq 0 ] || fail "needs root (it makes network namespaces)"
command -v ip >/dev/null || fail "needs ip (iproute2; scripts/install-deps.sh installs it)"
command -v openssl >/dev/null || fail "needs openssl (scripts/dev-certs.sh)"
[ -x "$binary" ] || fail "$binary is not executable"
binary=$(realpath "$binary")

# Hosts: a namespace each and an address on the bridge's subnet, which only the test's namespaces
# see (so it cannot clash with the machine's own networks).
bridge_ns=hl-br-$$
hosts=(store coord w1 w2 client)
declare -A host_ns=([store]=hl-store-$$ [coord]=hl-coord-$$ [w1]=hl-w1-$$ [w2]=hl-w2-$$
  [client]=hl-client-$$)
declare -A host_ip=([store]=10.77.0.10 [coord]=10.77.0.20 [w1]=10.77.0.31 [w2]=10.77.0.32
  [client]=10.77.0.40)
store_addr=${host_ip[store]}:7071
coord_addr=${host_ip[coord]}:7070

scratch=
logs=
namespaces=()
declare -A pid
passed=0

cleanup() {
  local status=$? ns p log running
  set +e
  # Every process in the test's namespaces is one it started; killing them ends their shells. A
  # shell that has not entered its namespace yet is caught by the next round.
  for _ in 1 2 3 4 5; do
    for ns in "${namespaces[@]}"; do
      for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p"; done
    done
    running=0
    for p in "${pid[@]}"; do kill -0 "$p" 2>/dev/null && running=1; done
    [ "$running" = 0 ] && break
    sleep 0.2
  done
  wait
  for ns in "${namespaces[@]}"; do ip netns del "$ns" 2>/dev/null; done
  if [ "$passed" = 1 ]; then
    rm -rf "$scratch"
  elif [ -n "$scratch" ]; then
    for log in "$logs"/*; do
      [ -s "$log" ] || continue
      echo "--- $log (end)" >&2
      tail -n 12 "$log" >&2
    done
    echo "multi_host_test: scratch files kept in $scratch" >&2
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# start NAME HOST CMD...: runs CMD in HOST's namespace in the background, its output in logs/NAME.
# pid[NAME] is a shell of the root namespace that waits for CMD and exits with its status: a CMD
# killed on purpose is then not reported by this shell, and `ip netns pids` finds CMD itself.
start() {
  local name=$1 host=$2
  shift 2
  (ip netns exec "${host_ns[$host]}" "$@" >"$logs/$name" 2>&1 || exit $?) 2>/dev/null &
  pid[$name]=$!
}

# wait_for SECONDS WHAT CMD...: polls CMD until it succeeds.
wait_for() {
  local deadline=$((SECONDS + $1)) what=$2
  shift 2
  until "$@"; do
    [ "$SECONDS" -lt "$deadline" ] || fail "timed out waiting for $what"
    sleep 0.05
  done
}

received_count() {  # results that submit has printed so far
  local n
  n=$(grep -c '^room ' "$logs/submit" 2>/dev/null) || true
  echo "${n:-0}"
}

started=$SECONDS

# --- Network: a bridge in a namespace of its own, a veth pair from it to each host.
ip netns add "$bridge_ns" || fail "'ip netns add' does not work here"
namespaces+=("$bridge_ns")
scratch=$(mktemp -d "${TMPDIR:-/tmp}/hl-netns.XXXXXX")
logs=$scratch/logs
mkdir -p "$logs"
ip -n "$bridge_ns" link set lo up
ip -n "$bridge_ns" link add br0 type bridge
ip -n "$bridge_ns" link set br0 up
for host in "${hosts[@]}"; do
  ns=${host_ns[$host]}
  ip netns add "$ns"
  namespaces+=("$ns")
  ip -n "$ns" link set lo up
  ip link add eth0 netns "$ns" type veth peer name "v-$host" netns "$bridge_ns"
  ip -n "$bridge_ns" link set "v-$host" master br0 up
  ip -n "$ns" addr add "${host_ip[$host]}/24" dev eth0
  ip -n "$ns" link set eth0 up
done

# --- Data: a corpus, its priors, and the single-process layouts to compare with.
"$binary" corpus --rooms "$rooms" --seed 1 --out "$scratch/corpus" >"$logs/corpus" 2>&1
"$binary" learn --corpus "$scratch/corpus" --store "$scratch/priors" >"$logs/learn" 2>&1
"$binary" layout --store "$scratch/priors" --in "$scratch/corpus/rooms" --out "$scratch/single" \
  --seed "$seed" --threads 1 --no-previews >"$logs/single" 2>&1 ||
  fail "the single-process layout failed"

# --- Certificates: the servers' certificate names the store's and the coordinator's addresses,
# which the clients dial (no --tls-server-name).
HL_CERT_NAMES="${host_ip[store]} ${host_ip[coord]}" \
  "$source_dir/scripts/dev-certs.sh" "$scratch/certs" >"$logs/certs" 2>&1
certs=$scratch/certs
server_tls=(--tls-cert "$certs/server.pem" --tls-key "$certs/server.key"
  --tls-client-ca "$certs/ca.pem" --tokens "$certs/tokens")

# --- The cluster. A server writes its port file once it listens.
start store store "$binary" store --listen "$store_addr" --store "$scratch/priors" \
  --port-file "$scratch/store.port" "${server_tls[@]}"
wait_for 20 "the store to listen" test -s "$scratch/store.port"

# To the store the coordinator is a client that only reads: the servers' certificate (mutual TLS)
# and the client token.
start coord coord "$binary" coordinator --listen "$coord_addr" --state "$scratch/state" \
  --store-addr "$store_addr" --port-file "$scratch/coord.port" --shard-size 4 \
  --heartbeat-timeout-ms 1500 --heartbeat-interval-ms 100 "${server_tls[@]}" \
  --tls-ca "$certs/ca.pem" --token-file "$certs/client.token"
wait_for 20 "the coordinator to listen" test -s "$scratch/coord.port"

for w in w1 w2; do
  start "$w" "$w" "$binary" worker --coordinator "$coord_addr" --slots 1 --id "$w" \
    --tls-ca "$certs/ca.pem" --tls-cert "$certs/worker.pem" --tls-key "$certs/worker.key" \
    --token-file "$certs/worker.token"
done
both_connected() {
  grep -q "worker w1 (dev-worker) connected" "$logs/coord" &&
    grep -q "worker w2 (dev-worker) connected" "$logs/coord"
}
wait_for 20 "both workers to connect" both_connected

# --- The job, from the client's host; its previews make it read the store over TLS too.
start submit client timeout 120 "$binary" submit --coordinator "$coord_addr" \
  --store-addr "$store_addr" --in "$scratch/corpus/rooms" --out "$scratch/out" --seed "$seed" \
  --job-id "netns-$$" --reconnect-s 20 --print-events --tls-ca "$certs/ca.pem" \
  --token-file "$certs/client.token"

# Worker 1's host goes once results arrive. Its process is frozen first, which pins the moment: the
# shards it holds cannot finish, so the job cannot end before the coordinator notices. Then its
# cable is cut, so the FIN that the kernel sends for a killed process's sockets has no wire; then
# the process and the namespace go.
deadline=$((SECONDS + 30))
until [ "$(received_count)" -ge "$tear_after" ]; do
  kill -0 "${pid[submit]}" 2>/dev/null || fail "submit ended before $tear_after results"
  [ "$SECONDS" -lt "$deadline" ] || fail "timed out waiting for $tear_after results"
  sleep 0.02
done
mapfile -t w1_pids < <(ip netns pids "${host_ns[w1]}")
[ "${#w1_pids[@]}" -gt 0 ] || fail "worker 1 exited before its host was torn down (logs/w1)"
kill -STOP "${w1_pids[@]}"
torn_after=$(received_count)
ip -n "$bridge_ns" link del v-w1
kill -KILL "${w1_pids[@]}"
wait "${pid[w1]}" || true
ip netns del "${host_ns[w1]}"

submit_status=0
wait "${pid[submit]}" || submit_status=$?

# --- What the client received.
[ "$submit_status" -eq 0 ] || fail "submit exited with $submit_status (124: it timed out)"
for host in store coord w2; do
  [ -n "$(ip netns pids "${host_ns[$host]}")" ] || fail "$host exited during the job (logs/$host)"
done
grep -q "worker w1 missed its heartbeats" "$logs/coord" ||
  fail "the coordinator did not report worker 1's missed heartbeats"

# A result is a line 'room SEQUENCE ROOM_ID LAYOUT_INDEX ok|error'; a corpus file is named after
# its room.
awk '$1 == "room" { print $3, $4 }' "$logs/submit" | sort >"$scratch/received"
(cd "$scratch/corpus/rooms" && ls) | sed 's/\.json$//' | sort >"$scratch/submitted"
received=$(wc -l <"$scratch/received")
duplicates=$(uniq -d "$scratch/received" | wc -l)
lost=$(cut -d' ' -f1 "$scratch/received" | sort -u | comm -23 "$scratch/submitted" - | wc -l)
failed=$(awk '$1 == "room" && $5 != "ok"' "$logs/submit" | wc -l)
reassignments=$(sed -nE 's/^submit: job .* ([0-9]+) reassignments, .*/\1/p' "$logs/submit")
job_seconds=$(sed -nE 's/^submit: job .* reassignments, ([0-9.]+) s -> .*/\1/p' "$logs/submit")

[ "$duplicates" -eq 0 ] || fail "$duplicates room layouts came back more than once"
[ "$lost" -eq 0 ] || fail "$lost rooms did not come back"
[ "$received" -eq "$rooms" ] || fail "$received results for $rooms rooms"
[ "$failed" -eq 0 ] || fail "$failed rooms failed"
[ "${reassignments:-0}" -gt 0 ] || fail "no task was re-assigned (did worker 1 hold none?)"
previews=$(find "$scratch/out/previews" -name '*.svg' | wc -l)
[ "$previews" -eq "$rooms" ] || fail "$previews previews for $rooms rooms (the client reads the store)"

# The layouts are the single process's, timings aside.
strip_timing() {  # strip_timing FROM TO: FROM's layouts with their timing fields zeroed, into TO.
  mkdir -p "$2"
  cp "$1"/layouts/*.json "$2"/
  sed -i -E 's/"(groupingUs|priorFetchUs|samplingUs|arrangingUs|totalUs)":-?[0-9]+/"\1":0/g' \
    "$2"/*.json
}
strip_timing "$scratch/single" "$scratch/compare/single"
strip_timing "$scratch/out" "$scratch/compare/cluster"
diff -rq "$scratch/compare/single" "$scratch/compare/cluster" >"$logs/diff" 2>&1 ||
  fail "the cluster's layouts differ from the single process's ($(wc -l <"$logs/diff") files)"

echo "multi_host_test: $rooms rooms submitted, $received results, $duplicates duplicates," \
  "$lost lost, worker 1 torn down after $torn_after results ($reassignments tasks reassigned)," \
  "job ${job_seconds} s, test $((SECONDS - started)) s"
passed=1
