#!/usr/bin/env bash
# Idempotent setup shared by `make demo` and `make test`: Debian packages, the Python venv with
# pinned tools, and the catkin build. Works on Debian 12 and 13 (package names common to both).
set -euo pipefail
cd "$(dirname "$0")/.."

# ROS tools (catkin, genmsg, rospy) must run on Debian's interpreter, not a pyenv one.
export PATH="/usr/bin:${PATH}"

DEBIAN_PACKAGES=(
  build-essential cmake pkg-config
  catkin python3-catkin-pkg ros-message-generation libstd-msgs-dev ros-std-msgs
  libeigen3-dev liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev libyaml-cpp-dev
  coinor-libclp-dev pybind11-dev
  librosbag-storage-dev  # the compiled bag reader of the analysis (_bag_columns)
  libgtest-dev googletest libbenchmark-dev
  clang-format
  python3-venv python3-dev python3-rosbag librostest-dev python3-rostest rosbash
  python3-actionlib python3-trajectory-msgs python3-sensor-msgs python3-roslaunch
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure python3-rospy
  python3-rosmaster python3-yaml python3-std-srvs python3-diagnostic-msgs python3-diagnostic-updater
  libegl1 libgl1-mesa-dri  # MuJoCo's off-screen rendering (EGL on Mesa's software driver)
)

missing=()
for package in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv from /usr/bin/python3 (with system site packages)"
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
stamp=.venv/.requirements.sha
if [ ! -f "$stamp" ] || ! sha256sum --quiet -c "$stamp" 2>/dev/null; then
  echo "setup: installing pinned Python packages"
  .venv/bin/pip install -q --disable-pip-version-check -r requirements.txt -r requirements-dev.txt
  # The project's own package, editable: the tactile-grasp command and the bindings built below.
  .venv/bin/pip install -q --disable-pip-version-check --no-deps -e .
  sha256sum requirements.txt requirements-dev.txt pyproject.toml setup.py >"$stamp"
fi

echo "setup: building (build/)"
# catkin snapshots the devel environment at configure time and keeps only folders that exist
# then: create them first, so that rostest nodes find the generated messages and libraries.
mkdir -p build/devel/lib/python3/dist-packages build/devel/lib/pkgconfig
# TGC_PYTHON_VENV: the devel space (and so every rostest node) sees the venv, see CMakeLists.txt.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCATKIN_ENABLE_TESTING=ON -DTGC_PYTHON_VENV="$PWD/.venv" >build/cmake.log 2>&1 || {
  cat build/cmake.log
  echo "setup: cmake failed (log: build/cmake.log)" >&2
  exit 1
}
grep -E "ros_control (found|not found)" build/cmake.log | sed 's/^-- /setup: /' || true
cmake --build build -j "$(nproc)" >build/build.log 2>&1 || {
  tail -n 40 build/build.log
  echo "setup: the build failed (full log: build/build.log)" >&2
  exit 1
}
