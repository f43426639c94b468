#!/usr/bin/env bash
# Setup (idempotent) and build into build/ (or $TT_BUILD_DIR). Prints the build directory last.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TT_BUILD_DIR:-$root/build}"
"$root/deploy/setup.sh" >&2
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >&2
cmake --build "$build" -j "$(nproc)" >&2
echo "$build"
