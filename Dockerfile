# throwmap in a container: the build stage installs with the project's own install
# script (the same one .ci/run and the README use), builds and runs the test suite; the
# runtime stage carries the binaries, the assets, the web front end and the EGL/Mesa
# runtime, and starts the server on the embedded Hubo model.
#
#   docker build -t throwmap .
#   docker run --rm -p 8080:8080 -e THROWMAP_TOKEN=secret -v throwmap-data:/data throwmap
#   docker run --rm --gpus all -e NVIDIA_DRIVER_CAPABILITIES=graphics,utility ... throwmap   # EGL on the GPU
#
# The build stage's scripts/build.sh also builds the web front end (Vite) and test.sh runs
# its browser tests (Debian's chromium, as root with --no-sandbox); `cmake --install` puts
# the built page in /opt/throwmap/share/throwmap/web, where the server finds it.

FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build && scripts/build.sh -DTHROWMAP_WERROR=ON -DTHROWMAP_ASSETS_DIR=/opt/throwmap/assets \
 && THROWMAP_ASSETS=/src/assets scripts/test.sh \
 && cmake --install build --prefix /opt/throwmap

FROM debian:12-slim AS runtime
COPY scripts/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
 && useradd --system --create-home --uid 10001 throwmap \
 && mkdir -p /data && chown throwmap /data
COPY --from=build /opt/throwmap /opt/throwmap
ENV THROWMAP_ASSETS=/opt/throwmap/assets PATH=/opt/throwmap/bin:$PATH
USER throwmap
VOLUME /data
EXPOSE 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/api/health || exit 1
# A non-loopback bind needs a token: pass it with -e THROWMAP_TOKEN=...
CMD ["throwmap-server", "--host", "0.0.0.0", "--port", "8080", "--data-dir", "/data"]
