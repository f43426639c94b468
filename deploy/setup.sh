#!/usr/bin/env bash
# Fresh-machine setup: installs every Debian package the project needs. Idempotent and non-interactive;
# it only calls apt-get when something is missing, through sudo when not run as root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev nlohmann-json3-dev libspdlog-dev libtinyxml2-dev
  libsundials-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  libmodbus-dev
  iproute2 util-linux python3 jq
  libzstd-dev liblz4-dev nodejs
  libwebsocketpp-dev libasio-dev chromium
  clang libclang-rt-14-dev
  openssl tcpdump
)

# The Node programs of the tests, each pinned by its package-lock.json: tests/record/js (the independent MCAP
# reader) and tests/view/js (the Foxglove WebSocket client of tt-view), both Foxglove's npm packages.
# Offline-safe: nothing to do when node_modules matches the lock file; skipped with a note when node is absent.
npm_packages() {
  local root; root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  command -v node >/dev/null || { echo "setup: node missing: the record and view tests that need it fail (TT_ALLOW_SKIP=1: skip)"; return 0; }
  command -v npm >/dev/null || "${as_root[@]}" apt-get install -y -q --no-install-recommends npm
  for folder in tests/record/js tests/view/js; do
    # npm writes node_modules/.package-lock.json after an install: newer than the lock file means current.
    if [ "$root/$folder/node_modules/.package-lock.json" -nt "$root/$folder/package-lock.json" ]; then
      echo "setup: $folder node_modules up to date"
    else
      (cd "$root/$folder" && npm ci --no-audit --no-fund)
    fi
  done
}
as_root=()
if [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null; then as_root=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  npm_packages
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  as_root=(sudo)
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -q
"${as_root[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
npm_packages
