# throwmap in a container. The build stage installs with the project's own install script
# (the same one .ci/run and the README use) on a bare Debian 12, configures with warnings
# as errors and builds the shipped binaries and the web front end; the runtime stage
# carries the binaries, the assets, the built page and the EGL/Mesa runtime, and runs the
# server as a non-root user on the /data volume. CI builds this file from an mmdebstrap
# minbase with podman and smoke-tests the image (scripts/container-check.sh).
#
#   podman build --format docker -t throwmap .        # or: docker build -t throwmap .
#   docker run --rm -p 8080:8080 -e THROWMAP_TOKEN_FILE=/run/secrets/token \
#     -v "$PWD/token:/run/secrets/token:ro" -v throwmap-data:/data throwmap
#   ... --gpus all -e NVIDIA_DRIVER_CAPABILITIES=graphics,utility ...    # EGL on the GPU
#
# Build arguments (none ends up in the runtime image):
#   NODE_EXTRA_CA_CERTS  a CA bundle for npm behind a TLS-intercepting proxy, mounted
#                        read-only for the build (podman/buildah):
#                        --volume /etc/proxy-ca:/media:ro --build-arg NODE_EXTRA_CA_CERTS=/media/proxy.crt
#   THROWMAP_TESTS=1     also build and run the whole test suite (scripts/test.sh) in the
#                        build stage; CI runs it on the host instead (default 0).
#   CCACHE_DIR, npm_config_cache  a ccache and an npm cache mounted for the build
#                        (--volume DIR:/mnt --build-arg CCACHE_DIR=/mnt/ccache
#                        --build-arg npm_config_cache=/mnt/npm): rebuilds compile only what changed.
# A build volume applies to every RUN of both stages and leaves its mount point behind:
# /mnt and /media exist (empty) in every Debian image, so they add nothing to the runtime image.

FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
ARG NODE_EXTRA_CA_CERTS
ARG CCACHE_DIR
ARG npm_config_cache
ARG THROWMAP_TESTS=0
COPY . .
# The binaries get the install prefix's asset path compiled in; installing before the
# tests run means the tests read the same (installed) assets the image ships.
RUN set -eu; \
    launcher=""; \
    if [ -n "${CCACHE_DIR:-}" ]; then \
      launcher="-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache"; \
      export CCACHE_BASEDIR=/src; \
    fi; \
    rm -rf build web/node_modules web/dist; \
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTHROWMAP_WERROR=ON \
      -DTHROWMAP_ASSETS_DIR=/opt/throwmap/assets $launcher; \
    if [ "$THROWMAP_TESTS" = 1 ]; then cmake --build build -j"$(nproc)"; \
    else cmake --build build -j"$(nproc)" --target throwmap throwmap-server; fi; \
    scripts/build-web.sh; \
    cmake --install build --prefix /opt/throwmap; \
    if [ "$THROWMAP_TESTS" = 1 ]; then scripts/test.sh; fi; \
    if [ -n "${CCACHE_DIR:-}" ]; then ccache --show-stats || true; fi

FROM debian:12-slim AS runtime
COPY scripts/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime \
 && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
 && useradd --system --create-home --uid 10001 throwmap \
 && mkdir -p /data && chown throwmap /data
COPY scripts/container-entrypoint.sh /usr/local/bin/throwmap-entrypoint
COPY --from=build /opt/throwmap /opt/throwmap
ENV THROWMAP_ASSETS=/opt/throwmap/assets PATH=/opt/throwmap/bin:$PATH
USER throwmap
VOLUME /data
EXPOSE 8080
# /api/health needs no token. THROWMAP_PORT moves the server (and this check) off 8080.
HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
  CMD curl -fsS --max-time 4 "http://127.0.0.1:${THROWMAP_PORT:-8080}/api/health" >/dev/null || exit 1
# Binds 0.0.0.0:8080, which needs a token: THROWMAP_TOKEN or, better, THROWMAP_TOKEN_FILE
# (a secret mount); never on the command line. Arguments after the image go to the server.
ENTRYPOINT ["throwmap-entrypoint"]
CMD []
