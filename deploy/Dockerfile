# hyperlayout image: one binary, every role (coordinator, worker, store, run).
# Build from the repository root: docker build -f deploy/Dockerfile -t hyperlayout:0.1.0 .
# It runs as the user hyperlayout, uid and gid 10001 (deploy/k8s names the same ids), and needs
# no writable file outside its volumes: a read-only root filesystem suits it.
FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN scripts/install-deps.sh
COPY . .
RUN HL_BUILD_DIR=/build scripts/build.sh hyperlayout

FROM debian:12-slim
RUN apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      libgrpc++1.51 libprotobuf32 librocksdb7.8 libtbb12 libspdlog1.10 libabsl20220623 \
      libtcmalloc-minimal4 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/hyperlayout /usr/local/bin/hyperlayout
# A fixed, numeric user: Kubernetes can check runAsNonRoot only against a numeric USER.
RUN groupadd --system --gid 10001 hyperlayout \
    && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/hyperlayout --no-create-home \
         --shell /usr/sbin/nologin hyperlayout \
    && mkdir -p /var/lib/hyperlayout && chown 10001:10001 /var/lib/hyperlayout
USER 10001:10001
WORKDIR /var/lib/hyperlayout
# The cluster's gRPC port and the plaintext health-only port (--health-listen).
EXPOSE 7070 7072
ENTRYPOINT ["/usr/local/bin/hyperlayout"]
CMD ["--help"]
