#!/usr/bin/env bash
# Installs the Debian packages this project builds with (skipping those already installed),
# then configures and builds it in build/ (Release, Ninja). Safe to run again.
#
#   deploy/setup.sh            install + configure + build
#   deploy/setup.sh --no-build install only
set -euo pipefail
cd "$(dirname "$0")/.."

build=1
for arg in "$@"; do
  case "$arg" in
    --no-build) build=0 ;;
    -h | --help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown argument $arg (try --help)" >&2; exit 2 ;;
  esac
done

packages=(
  cmake ninja-build g++ pkg-config
  cyclonedds-dev cyclonedds-tools libddsc0debian
  libprotobuf-dev protobuf-compiler
  libabsl-dev libgflags-dev libgoogle-glog-dev
  libgtest-dev libgmock-dev libbenchmark-dev libeigen3-dev
  python3 python3-matplotlib
  openssl strace
  clang-format  # tests/tools/format_test.sh
  dpkg-dev  # cpack -G DEB: dpkg-shlibdeps finds the .deb's Depends (tests/install)
  libcpp-httplib-dev libjs-chart.js  # mndq_dashboard: its HTTP server, the page's charts
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/), its tests
  prometheus chromium python3-websocket  # tests/deploy/dashboard_test: a real scraper, a real browser
  clang-14 libclang-rt-14-dev llvm-14  # deploy/test.sh: libFuzzer targets, symbolized reports
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages already installed"
fi

if ((!build)); then exit 0; fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build
