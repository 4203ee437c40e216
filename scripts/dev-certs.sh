#!/usr/bin/env bash
# Makes what a secured local cluster needs, with openssl, into DIR (default: certs/):
#   ca.pem ca.key           a CA for this cluster only
#   server.pem server.key   coordinator and store certificate (names: localhost, 127.0.0.1, ::1,
#                           coordinator, store and $HL_CERT_NAMES, space separated; an IPv4 or
#                           IPv6 address there becomes an IP name, anything else a DNS name)
#   worker.pem worker.key   a worker client certificate (mutual TLS)
#   tokens                  the servers' tokens file (SHA-256 hashes only)
#   client.token worker.token admin.token   the secrets, one per role
# Usage: scripts/dev-certs.sh [DIR] [DAYS]. An existing DIR is left alone unless HL_CERT_FORCE=1.
set -euo pipefail
dir=${1:-certs}
days=${2:-365}
if [ -f "$dir/ca.pem" ] && [ "${HL_CERT_FORCE:-0}" != 1 ]; then
  echo "dev-certs: $dir/ca.pem exists (HL_CERT_FORCE=1 makes new ones)" >&2
  exit 0
fi
command -v openssl >/dev/null || { echo "dev-certs: openssl is not installed" >&2; exit 2; }
mkdir -p "$dir"
umask 077
cd "$dir"

openssl req -x509 -newkey rsa:2048 -nodes -sha256 -days "$days" -subj "/CN=hyperlayout dev CA" \
  -keyout ca.key -out ca.pem 2>/dev/null

sans="DNS:localhost,IP:127.0.0.1,IP:::1,DNS:coordinator,DNS:store"
for name in ${HL_CERT_NAMES:-}; do
  if [[ $name =~ ^[0-9]+(\.[0-9]+){3}$ || $name == *:* ]]; then
    sans="$sans,IP:$name"
  else
    sans="$sans,DNS:$name"
  fi
done

issue() {  # issue NAME CN USAGE SANS
  local name=$1 cn=$2 usage=$3 alt=$4
  openssl req -newkey rsa:2048 -nodes -sha256 -subj "/CN=$cn" -keyout "$name.key" \
    -out "$name.csr" 2>/dev/null
  {
    echo "basicConstraints=CA:FALSE"
    echo "keyUsage=digitalSignature,keyEncipherment"
    echo "extendedKeyUsage=$usage"
    [ -n "$alt" ] && echo "subjectAltName=$alt"
  } >"$name.ext"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -days "$days" \
    -sha256 -extfile "$name.ext" -out "$name.pem" 2>/dev/null
  rm -f "$name.csr" "$name.ext"
}
# The servers' certificate also authenticates the coordinator to a standalone store.
issue server hyperlayout-server serverAuth,clientAuth "$sans"
issue worker hyperlayout-worker clientAuth "DNS:hyperlayout-worker"
rm -f ca.srl

: >tokens
for role in client worker admin; do
  token=$(openssl rand -hex 24)
  printf '%s\n' "$token" >"$role.token"
  hash=$(printf '%s' "$token" | openssl dgst -sha256 -r | cut -d' ' -f1)
  printf 'sha256:%s %s %s\n' "$hash" "dev-$role" "$role" >>tokens
done
chmod 644 ca.pem server.pem worker.pem tokens
echo "dev-certs: CA, server and worker certificates and tokens in $dir"
