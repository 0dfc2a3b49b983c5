#!/usr/bin/env bash
# README command 1: builds (installing what is missing) and runs the main job, an edmd cooling
# run of the seed paper's scene (studies/scenes/default.toml), into out/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh" "$here/build" >/dev/null
mkdir -p "$here/out"
"$here/build/edmd/edmd" run "$here/studies/scenes/default.toml" \
    --output "$here/out/default.h5" --summary "$here/out/default.json" "$@"
echo "output: $here/out/default.h5 (H5MD), summary: $here/out/default.json"
