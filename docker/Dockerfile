# harbour's images (docs/deploy.md). Multi-stage: the build stage compiles harbour on Debian 12 and
# packs it as the Debian package; the runtime stage installs that package, so it holds only the
# runtime packages dpkg-shlibdeps found, and runs as a non-root user.
#
#   podman build -f docker/Dockerfile -t harbour:latest .          # (or docker build …)
#   podman build -f docker/Dockerfile --build-arg BASE=localhost/bookworm-min -t harbour .
#
# BASE: any Debian 12 image; the default needs a registry, localhost/bookworm-min is made from
# Debian's archive with debootstrap where there is none (scripts/containers.sh --base).
ARG BASE=debian:bookworm-slim

FROM ${BASE} AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      build-essential cmake ninja-build pkg-config git ca-certificates dpkg-dev file \
      cyclonedds-dev cyclonedds-tools libeigen3-dev libspdlog-dev libfmt-dev libcxxopts-dev libsqlite3-dev \
      libtomlplusplus-dev nlohmann-json3-dev libgeographiclib-dev libgps-dev libboost-dev \
 && rm -rf /var/lib/apt/lists/*
COPY . /src
# The context has no .git (.dockerignore): the version comes in as a build argument, e.g.
# --build-arg HARBOUR_VERSION=$(build/release/bin/harbour --version | cut -d' ' -f2).
ARG HARBOUR_VERSION=
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DHARBOUR_BUILD_TESTS=OFF -DHARBOUR_BUILD_BENCH=OFF -DHARBOUR_VERSION_OVERRIDE="${HARBOUR_VERSION}" \
 && cmake --build /build \
 && cd /build && cpack -G DEB \
 && mkdir /deb && mv /build/harbour_*.deb /deb/

FROM ${BASE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /deb/ /tmp/deb/
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends /tmp/deb/harbour_*.deb gpsd \
 && rm -rf /var/lib/apt/lists/* /tmp/deb \
 && useradd --system --create-home --home-dir /home/harbour --uid 10001 harbour \
 && install -d -o harbour -g harbour /data /models
USER harbour
# /data (the log) and /models: named volumes are created from these directories, owned by the
# user the services run as. gpsd is in the image for the hil profile.
WORKDIR /home/harbour
# Every DDS process of a deployment reads its configuration from a file mounted by compose; the
# loopback one shipped with the package is the default for a single host.
ENV CYCLONEDDS_URI=file:///usr/share/harbour/dds/cyclonedds-loopback.xml
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 CMD ["harbour", "--version"]
CMD ["harbour", "--help"]
