#!/usr/bin/env bash
# Installs what is missing, builds in Release, and runs the main job on the built-in phantoms,
# writing its results into <repo>/results (or the folder given with --output).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
"$repo/Scripts/setup.sh"
plugin="$(find "$build_dir" -name FoldRemoval.so -path '*plugins/FoldRemoval/*' | head -n 1)"
export FOLDREMOVAL_PLUGIN="$plugin"
# -n: start the free-display search at a random number, so that two runs started at once on
# one machine do not both pick :99 (xvfb-run -a races) and lose their X server.
exec xvfb-run -a -n $((100 + RANDOM % 800)) -s "-screen 0 1280x1024x24 -noreset" \
  pvbatch --force-offscreen-rendering "$repo/Scripts/main_job.py" --output "$repo/results" "$@"
