#!/usr/bin/env bash
# Installs what is missing, builds in Release, and runs the whole test suite (C++ unit tests,
# pvbatch/pvpython tests, rendering and GUI tests) under one Xvfb server, TEST_JOBS tests at a
# time (default: the number of cores). Exit status is non-zero when any test fails.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
"$repo/Scripts/setup.sh"
cd "$build_dir"
# One X server for the whole run: more reliable than one per test (see README). -noreset:
# by default Xvfb resets when its last client disconnects, and a test that connects during
# that reset fails with "bad X server connection".
# -n: start the free-display search at a random number, so that two runs started at once on
# one machine do not both pick :99 (xvfb-run -a races) and lose their X server.
exec xvfb-run -a -n $((100 + RANDOM % 800)) -s "-screen 0 1280x1024x24 -noreset" ctest --output-on-failure -j "${TEST_JOBS:-$(nproc)}" "$@"
