#!/usr/bin/env bash
# The test command of the README: setup, build, then every CTest test.
# Tests that use DDS (labels dds, replay) run inside a network namespace of their own with only loopback up,
# as a second guard behind the `local` profile; where the machine does not allow one they run on the host
# with the profile alone.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$("$root/deploy/build.sh")"
jobs="$(nproc)"

status=0
echo "== tests without DDS"
ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE 'dds|replay' || status=1

echo "== DDS tests (labels dds, replay)"
netns=()
if [ "$(id -u)" -eq 0 ] && unshare --net true 2>/dev/null; then
  netns=(unshare --net)
elif unshare -rn true 2>/dev/null; then
  netns=(unshare -rn)
else
  echo "tests: no private network namespace here; DDS tests rely on the local profile alone" >&2
fi
if [ ${#netns[@]} -gt 0 ]; then
  "${netns[@]}" bash -c 'ip link set lo up && exec ctest --test-dir "$0" --output-on-failure -L "dds|replay"' "$build" || status=1
else
  ctest --test-dir "$build" --output-on-failure -L 'dds|replay' || status=1
fi

# Shared-memory files that a killed participant could not remove (fastdds shm clean, plus unmapped port files).
bash "$root/tests/dds/clean_shm.sh" $(seq 0 232) >/dev/null
exit $status
