# A coordinator hosting the prior store, and two workers, secured as every deployment should be:
# TLS on the coordinator's port, client certificates for workers, tokens for every caller.
# First make the secrets:
#   scripts/dev-certs.sh deploy/certs
# then: docker compose -f deploy/compose.yaml up --scale worker=2
# On its first start the shared volume gets the default corpus and its priors (priors-bootstrap
# learns only into an empty store: later starts keep the priors). Submit from the host with the
# client token:
#   hyperlayout submit --coordinator localhost:7070 --tls-ca deploy/certs/ca.pem \
#     --token-file deploy/certs/client.token --in rooms/ --out out/
# The coordinator's health, in plaintext for probes without TLS, is on the host's 127.0.0.1:7072
# (grpc.health.v1.Health only).
services:
  default-corpus:
    build: {context: .., dockerfile: deploy/Dockerfile}
    image: hyperlayout:0.1.0
    command: ["corpus", "--rooms", "2000", "--seed", "1", "--out", "/var/lib/hyperlayout/corpus"]
    volumes: ["hyperlayout:/var/lib/hyperlayout"]
  priors-bootstrap:
    image: hyperlayout:0.1.0
    command: ["learn", "--if-empty", "--corpus", "/var/lib/hyperlayout/corpus",
              "--store", "/var/lib/hyperlayout/priors"]
    volumes: ["hyperlayout:/var/lib/hyperlayout"]
    depends_on: {default-corpus: {condition: service_completed_successfully}}
  coordinator:
    image: hyperlayout:0.1.0
    command: ["coordinator", "--listen", "0.0.0.0:7070", "--state", "/var/lib/hyperlayout/state",
              "--store", "/var/lib/hyperlayout/priors", "--health-listen", "0.0.0.0:7072",
              "--tls-cert", "/run/secrets/server.pem", "--tls-key", "/run/secrets/server.key",
              "--tls-client-ca", "/run/secrets/ca.pem", "--tokens", "/run/secrets/tokens"]
    ports: ["7070:7070", "127.0.0.1:7072:7072"]
    volumes: ["hyperlayout:/var/lib/hyperlayout"]
    secrets: [server.pem, server.key, ca.pem, tokens]
    depends_on: {priors-bootstrap: {condition: service_completed_successfully}}
  worker:
    image: hyperlayout:0.1.0
    command: ["worker", "--coordinator", "coordinator:7070", "--tls-ca", "/run/secrets/ca.pem",
              "--tls-cert", "/run/secrets/worker.pem", "--tls-key", "/run/secrets/worker.key",
              "--token-file", "/run/secrets/worker.token"]
    depends_on: [coordinator]
    restart: on-failure
    secrets: [ca.pem, worker.pem, worker.key, worker.token]
volumes:
  hyperlayout: {}
secrets:
  ca.pem: {file: certs/ca.pem}
  server.pem: {file: certs/server.pem}
  server.key: {file: certs/server.key}
  tokens: {file: certs/tokens}
  worker.pem: {file: certs/worker.pem}
  worker.key: {file: certs/worker.key}
  worker.token: {file: certs/worker.token}
