# Build stage: the same install script as a developer machine, a Release build, the test suite.
FROM debian:bookworm AS build
COPY tools/install-deps.sh /src/tools/install-deps.sh
RUN /src/tools/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLSLAM_USE_CCACHE=OFF \
 && cmake --build /build --parallel "$(nproc)" \
 && cd /build && ctest --output-on-failure --parallel "$(nproc)" \
 && cmake --install /build --prefix /opt/latentslam

# Runtime stage: the shared libraries the apps load, the installed apps, nothing to build with.
FROM debian:bookworm-slim AS runtime
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      libtorch1.13 libopenblas0-openmp libhdf5-cpp-103-1 libspdlog1.10 libopencv-core406 libopencv-imgproc406 \
      libopencv-imgcodecs406 libopencv-videoio406 libceres3 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/latentslam /opt/latentslam
# No ROS in the runtime image: lslam-ros needs the ROS 1 libraries, so it stays in the build stage
# (docs/ros.md: build where ROS is installed).
RUN rm -f /opt/latentslam/bin/lslam-ros /opt/latentslam/share/latentslam/lslam-ros \
 && rm -rf /opt/latentslam/share/latentslam/launch /opt/latentslam/share/latentslam/package.xml
COPY tools/docker-entrypoint.sh /usr/local/bin/docker-entrypoint.sh
ENV PATH=/opt/latentslam/bin:$PATH
ENTRYPOINT ["/usr/local/bin/docker-entrypoint.sh"]
CMD ["--help"]
