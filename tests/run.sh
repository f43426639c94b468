#!/usr/bin/env bash
# The test command of the README: setup, build, then every CTest test.
# Tests that use DDS (labels dds, replay) run inside a network namespace of their own with only loopback up,
# as a second guard behind the `local` profile; where the machine does not allow one they run on the host
# with the profile alone.
# Strict, as CI is (CI=true is exported): a test that cannot set up what it needs (root, namespaces, a tool)
# fails and names what is missing. TT_ALLOW_SKIP=1 turns those into skips, for a developer's machine.
# Ends with one line for both halves, `N passed, N failed, N skipped` (cleanup fixtures are not counted as
# tests; a failed one counts as a failure), after the tests that ran something again (`RETRY:` lines).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export CI="${CI:-true}"
allow_skip=OFF
[ "${TT_ALLOW_SKIP:-0}" = 1 ] && allow_skip=ON
build="$("$root/deploy/build.sh")"
# The test properties (SKIP_RETURN_CODE, the tests' TT_ALLOW_SKIP) follow this run's choice.
cmake -S "$root" -B "$build" -DTT_ALLOW_SKIP="$allow_skip" >/dev/null
jobs="$(nproc)"
results="$build/Testing/run"
mkdir -p "$results"
rm -f "$results"/*.xml "$results"/*.json

status=0
echo "== tests without DDS"
ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE 'dds|replay|campaign' --output-junit "$results/unit.xml" || status=1

echo "== DDS tests (labels dds, replay)"
netns=()
if [ "$(id -u)" -eq 0 ] && unshare --net true 2>/dev/null; then
  netns=(unshare --net)
elif unshare -rn true 2>/dev/null; then
  netns=(unshare -rn)
elif [ "$allow_skip" = ON ]; then
  echo "tests: no private network namespace here; DDS tests rely on the local profile alone (TT_ALLOW_SKIP=1)" >&2
else
  echo "tests: FAIL: no private network namespace here (unshare --net or unshare -rn); TT_ALLOW_SKIP=1 runs the" \
       "DDS tests on the host with the local profile alone" >&2
  status=1
fi
dds_ran=0
if [ ${#netns[@]} -gt 0 ]; then
  dds_ran=1
  "${netns[@]}" bash -c 'ip link set lo up &&
      exec ctest --test-dir "$0" --output-on-failure -L "dds|replay" -LE campaign --output-junit "$1"' "$build" "$results/dds.xml" ||
    status=1
elif [ "$allow_skip" = ON ]; then
  dds_ran=1
  ctest --test-dir "$build" --output-on-failure -L 'dds|replay' -LE campaign --output-junit "$results/dds.xml" || status=1
fi

# Shared-memory files that a killed participant could not remove (fastdds shm clean, plus unmapped port files).
bash "$root/tests/dds/clean_shm.sh" $(seq 0 232) >/dev/null

# The cleanup fixtures, by name, from ctest's own listing: they are steps, not tests.
ctest --test-dir "$build" --show-only=json-v1 >"$results/tests.json"
python3 - "$results/tests.json" "$results/unit.xml" "$results/dds.xml" "$dds_ran" <<'EOF' || status=1
import json, os, sys, xml.etree.ElementTree as ET
listing, junits, dds_ran = sys.argv[1], sys.argv[2:4], sys.argv[4] == "1"
fixtures = set()
for t in json.load(open(listing))["tests"]:
    for p in t.get("properties", []):
        if p["name"] in ("FIXTURES_CLEANUP", "FIXTURES_SETUP"):
            fixtures.add(t["name"])
passed = failed = skipped = 0
retries = []
for path in junits:
    if not os.path.exists(path):
        if path.endswith("dds.xml") and not dds_ran:
            continue
        print(f"tests: no results in {path}: counted as one failure", file=sys.stderr)
        failed += 1
        continue
    for case in ET.parse(path).getroot().iter("testcase"):
        name = case.get("name")
        out = "".join(e.text or "" for e in case.iter("system-out"))
        retries += [f"{name}: {l.strip()}" for l in out.splitlines() if "RETRY:" in l]
        bad = case.find("failure") is not None or case.find("error") is not None or case.get("status") == "fail"
        skip = case.find("skipped") is not None or case.get("status") in ("notrun", "disabled")
        if name in fixtures:
            failed += 1 if bad else 0
        elif bad:
            failed += 1
        elif skip:
            skipped += 1
        else:
            passed += 1
for r in retries:
    print(f"retried: {r}")
print(f"{len(retries)} retried")
print(f"{passed} passed, {failed} failed, {skipped} skipped")
sys.exit(1 if failed else 0)
EOF
exit $status
