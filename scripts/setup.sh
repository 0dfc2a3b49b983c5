#!/usr/bin/env bash
# Installs the Debian 12 packages the toolkit needs (only those missing; apt-get update once; with
# GG_TEST_DEPS=1 also those only the tests use)
# and configures + builds a tree. Usage: [GG_TARGETS="edmd softdem"] scripts/setup.sh [BUILD_DIR] [extra cmake args...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
shift || true

packages=(cmake g++ make git pkg-config libhdf5-dev hdf5-tools libgtest-dev libbenchmark-dev
          libcli11-dev libtomlplusplus-dev libfmt-dev
          python3-numpy python3-scipy python3-h5py python3-matplotlib python3-dev pybind11-dev)
# What only the tests use (scripts/test.sh sets GG_TEST_DEPS): MDAnalysis, for the H5MD round trip.
if [ -n "${GG_TEST_DEPS:-}" ]; then packages+=(python3-mdanalysis); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# GG_TARGETS="edmd softdem" builds only those targets (the demo); default: everything.
if [ -n "${GG_TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build "$build" -j"$(nproc)" --target $GG_TARGETS
else
  cmake --build "$build" -j"$(nproc)"
fi
