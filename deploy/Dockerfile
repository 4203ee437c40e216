# hyperlayout image: one binary, every role (coordinator, worker, store, run).
# Build from the repository root: docker build -f deploy/Dockerfile -t hyperlayout .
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
RUN useradd --system --home /var/lib/hyperlayout hyperlayout && mkdir -p /var/lib/hyperlayout \
    && chown hyperlayout /var/lib/hyperlayout
USER hyperlayout
WORKDIR /var/lib/hyperlayout
ENTRYPOINT ["/usr/local/bin/hyperlayout"]
CMD ["--help"]
