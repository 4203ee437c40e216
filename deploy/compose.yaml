# A coordinator hosting the prior store, and two workers, secured as every deployment should be:
# TLS on the coordinator's port, client certificates for workers, tokens for every caller.
# First make the secrets and learn priors into the shared volume:
#   scripts/dev-certs.sh deploy/certs
#   docker compose run --rm coordinator corpus --rooms 2000 --out /var/lib/hyperlayout/corpus
#   docker compose run --rm coordinator learn --corpus /var/lib/hyperlayout/corpus --store /var/lib/hyperlayout/priors
# then: docker compose up --scale worker=2
# and submit from the host with the client token:
#   hyperlayout submit --coordinator localhost:7070 --tls-ca deploy/certs/ca.pem \
#     --token-file deploy/certs/client.token --in rooms/ --out out/
services:
  coordinator:
    build: {context: .., dockerfile: deploy/Dockerfile}
    image: hyperlayout:latest
    command: ["coordinator", "--listen", "0.0.0.0:7070", "--state", "/var/lib/hyperlayout/state",
              "--store", "/var/lib/hyperlayout/priors",
              "--tls-cert", "/run/secrets/server.pem", "--tls-key", "/run/secrets/server.key",
              "--tls-client-ca", "/run/secrets/ca.pem", "--tokens", "/run/secrets/tokens"]
    ports: ["7070:7070"]
    volumes: ["hyperlayout:/var/lib/hyperlayout"]
    secrets: [server.pem, server.key, ca.pem, tokens]
  worker:
    image: hyperlayout:latest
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
