#!/usr/bin/env bash
# Installs everything papertrack needs to build, test and run, from Debian's packages only.
# Idempotent: packages already present are left alone; safe to run on every CI start.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  clang-format
  clang libclang-rt-14-dev  # libFuzzer and the sanitizers of the fuzz harnesses (scripts/fuzz.sh)
  libeigen3-dev
  libboost-dev  # Boost.Statechart (header-only): the task controller's state machine
  libopencv-dev libopencv-contrib-dev
  libbullet-dev
  libceres-dev
  cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  libapriltag-dev
  nlohmann-json3-dev
  libyaml-cpp-dev  # reads the calibration files (common/geometry/src/yaml_storage.hpp)
  poppler-utils qpdf  # tests check sheet.pdf with pdftoppm and qpdf --check
  libjpeg-turbo-progs  # tests read JPEGs written by a second encoder (cjpeg, jpegtran)
  iproute2
  openssl  # deploy/security/make_identities.sh: the DDS Security test CA and identities (docs/security.md)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
