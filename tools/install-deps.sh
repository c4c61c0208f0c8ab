#!/usr/bin/env bash
# Installs every build, test and interoperability dependency of latentslam from Debian's
# packages (bookworm). Idempotent: packages already present are not fetched again.
# Run as root (or with sudo available). Nothing is downloaded from anywhere but apt.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libtorch-dev            # PyTorch 1.13 C++ frontend + TorchScript (train/, infer/)
  libgloo-dev             # Gloo's headers, for libtorch's c10d ProcessGroupGloo (distributed training)
  libdnnl-dev             # oneDNN's headers (libtorch's own CPU kernels): the native posterior step (infer/)
  libopenblas0-openmp     # an optimised BLAS for libtorch's linear layers (Debian's default libblas3 is the
                          # reference one: 5x slower posterior steps in Python; docs/BENCHMARKS.md)
  libopencv-dev           # image ops, video and camera input, PNG output
  libeigen3-dev           # SLAM core linear algebra
  libceres-dev            # the robust pose-graph back end (lib/latentslam/slam/robust_pose_graph.h)
  libhnswlib-dev          # the approximate view-cell search, header only (lib/latentslam/slam/cell_index.h)
  libhdf5-dev             # flight files (C++ API)
  libbz2-dev liblz4-dev   # compressed chunks of ROS bags (lslam-import bag)
  libspdlog-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev   # libFuzzer targets (tests/fuzz, tools/fuzz.sh)
  python3 python3-torch python3-h5py python3-numpy   # interoperability tests only
  python3-protobuf        # reads the TensorBoard event files back in tests (tests/python/read_tfevents.py)
  pybind11-dev python3-dev python3-pytest   # the latentslam Python module (python/) and its tests
  chromium                # the map viewer's test in a real browser (tests/browser)
  shellcheck              # the shell scripts' check (ctest shellcheck)
  clang-format clang-tidy # the house style (tools/style.sh)
  # ROS 1 (Debian's own packages, ROS core 1.15-1.16): lslam-ros, its test's roscore, rosbag and bag writer
  ros-core libroscpp-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libvisualization-msgs-dev libtf2-msgs-dev libstd-srvs-dev libstd-msgs-dev
  python3-rosbag python3-rospy python3-sensor-msgs python3-nav-msgs python3-std-msgs
  # the node's own message types for rosservice and rostopic (docs/ros.md)
  python3-std-srvs python3-visualization-msgs python3-geometry-msgs python3-tf2-msgs
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
