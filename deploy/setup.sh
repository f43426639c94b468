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
  clang libclang-rt-14-dev
  openssl tcpdump
)

# The independent MCAP reader of tests/record (Foxglove's npm packages, pinned by its package-lock.json).
# Offline-safe: nothing to do when node_modules matches the lock file; skipped with a note when node is absent.
npm_reader() {
  local dir; dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/record/js"
  command -v node >/dev/null || { echo "setup: node missing: the record tests will skip the independent reader"; return 0; }
  command -v npm >/dev/null || "${as_root[@]}" apt-get install -y -q --no-install-recommends npm
  # npm writes node_modules/.package-lock.json after an install: newer than the lock file means current.
  if [ "$dir/node_modules/.package-lock.json" -nt "$dir/package-lock.json" ]; then
    echo "setup: tests/record/js node_modules up to date"
  else
    (cd "$dir" && npm ci --no-audit --no-fund)
  fi
}
as_root=()
if [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null; then as_root=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  npm_reader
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
npm_reader
