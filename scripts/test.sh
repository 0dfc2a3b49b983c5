#!/usr/bin/env bash
# README command 2: builds (installing what is missing) and runs the whole test suite with ctest.
#   scripts/test.sh              Release build in build/, all tests
#   scripts/test.sh --sanitize   ASan/UBSan build in build-asan/, all tests but the long ones
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export GG_TEST_DEPS=1 # MDAnalysis too (tests/regression/test_mdanalysis.py)
if [ "${1:-}" = "--sanitize" ]; then
  "$here/scripts/setup.sh" "$here/build-asan" -DGG_SANITIZE=ON -DGG_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
  cd "$here/build-asan"
  ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j2 -LE long
else
  "$here/scripts/setup.sh" "$here/build"
  cd "$here/build"
  ctest --output-on-failure -j2
fi
