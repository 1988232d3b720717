#!/usr/bin/env bash
# The project's source checks, run by CI before the tests:
# - the algorithms under Filters/Core stay free of VTK: no file there includes a VTK header;
# - every C++ file is formatted with the repository's .clang-format (VTK's style).
# Exit status non-zero, with the offending files listed, when a check fails.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
status=0

vtk_includes=$(grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]vtk' Filters/Core || true)
if [ -n "$vtk_includes" ]; then
  echo "check-sources: Filters/Core must not include VTK headers (move the VTK part to Filters/<Stage>/):" >&2
  echo "$vtk_includes" >&2
  status=1
fi

if ! command -v clang-format >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "check-sources: clang-format is missing; run as root to install it." >&2
    exit 1
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends clang-format >/dev/null
fi
mapfile -t sources < <(git ls-files '*.h' '*.cpp' '*.cxx')
unformatted=()
for f in "${sources[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || unformatted+=("$f")
done
if ((${#unformatted[@]})); then
  echo "check-sources: not formatted with .clang-format (run clang-format -i on them):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  status=1
fi

[ "$status" -eq 0 ] && echo "check-sources: Filters/Core is VTK-free; ${#sources[@]} C++ files formatted"
exit "$status"
