#!/usr/bin/env bash
# The shadow monitor's campaign (issue 14): with both cores busy (two busy loops beside the rig's processes;
# tt-rig-emulator and tt-bridge run SCHED_FIFO as shadow.json asks), learn the thresholds on a healthy run,
# then N healthy runs of eq. 31 and eq. 32 (false alarms), then each fault case once (detection times).
# Prints the figures; the test binary's own output is kept in $OUT. Run as root (network namespace, SCHED_FIFO).
#   bench/monitor/shadow_campaign.sh BUILD_DIR [N=20] [OUT=/tmp/shadow-campaign]
set -u
build="${1:?build dir}"; runs="${2:-20}"; out="${3:-/tmp/shadow-campaign}"
test="$build/bin/tt_shadow_monitor_test"
[ -x "$test" ] || { echo "no $test: build tt_shadow_monitor_test first" >&2; exit 2; }
mkdir -p "$out"
load=()
for _ in 1 2; do sh -c 'while :; do :; done' & load+=($!); done
trap 'kill "${load[@]}" 2>/dev/null' EXIT
run() { unshare --net bash -c 'ip link set lo up && exec "$@"' _ "$@"; }
echo "load: ${#load[@]} busy loops; $(nproc) cores; $(date -u +%FT%TZ)"
run "$test" --gtest_filter='ShadowMonitorLearning.*' > "$out/learn.log" 2>&1 || { echo "learning failed: $out/learn.log"; exit 1; }
grep -h "learned " "$out/learn.log"
run "$test" --gtest_filter='ShadowMonitorHealthy.*' --gtest_repeat="$runs" > "$out/healthy.log" 2>&1
ok=$(grep -c '^\[       OK \] ShadowMonitorHealthy' "$out/healthy.log"); failed=$(grep -c '^\[  FAILED  \] ShadowMonitorHealthy.*ms)' "$out/healthy.log")
alarms=$(grep -c "left the shadow's prediction" "$out/healthy.log")
echo "healthy runs: $ok without an alarm, $failed with ($alarms alarms raised in all)"
run "$test" --gtest_filter='ShadowMonitor.*' > "$out/faults.log" 2>&1
grep -h "detected after\|not detected\|false alarms before" "$out/faults.log"
grep -h "^\[  FAILED  \].*ms)" "$out/faults.log"
bash "$(dirname "$0")/../../tests/dds/clean_shm.sh" 190 191 192 193 194 195 196 197 198 199 >/dev/null 2>&1
exit 0
