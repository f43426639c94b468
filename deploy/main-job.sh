#!/usr/bin/env bash
# The main job: on a fresh machine, install, build, and run the simulated rig doing the paper's trajectories
# end to end over DDS (planner -> IK -> twin, `local` profile, sim time): the eq. 31 circle for three periods,
# then the eq. 32 line, first with the quasi-static IK for comparison, then with the dynamic feed-forward; and the
# same goals through the hardware path (tt-bridge and tt-rig-emulator, the hydraulic test rig, wall clock: the
# emulator runs in real time), so that summary.json's `rigs` section shows both paths side by side.
# Prints the summary; its path is the last line.
#   --hydraulic   also run the hydraulic twin (summary-hydraulic.json)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
hydraulic=0
for arg in "$@"; do
  case "$arg" in
    --hydraulic) hydraulic=1 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "main-job: unknown option $arg" >&2; exit 2 ;;
  esac
done

build="$("$root/deploy/build.sh")"
out="${TT_OUT_DIR:-$root/out}"
mkdir -p "$out"
cd "$out"
rm -f summary.json summary-quasistatic.json summary-bridge.json

# DDS stays on this host: the local profile whitelists 127.0.0.1; where the machine allows it, a network
# namespace with only loopback up is a second guard.
netns=()
if [ "$(id -u)" -eq 0 ] && unshare --net true 2>/dev/null; then netns=(unshare --net)
elif unshare -rn true 2>/dev/null; then netns=(unshare -rn); fi
launch() {
  if [ ${#netns[@]} -gt 0 ]; then
    "${netns[@]}" bash -c 'ip link set lo up && exec "$0" "$1"' "$build/bin/tt-launch" "$1"
  else
    "$build/bin/tt-launch" "$1"
  fi
}

status=0
# The hardware path first (wall clock, about 20 s): the main run reads its summary for the rigs section.
launch "$root/deploy/deployments/bridge-main-job.json" >bridge.log 2>&1 || {
  echo "main-job: the hardware-path run failed (see $out/bridge.log)" >&2; status=1; }
launch "$root/deploy/deployments/main-job-quasistatic.json" >quasistatic.log 2>&1 || {
  echo "main-job: the quasi-static comparison run failed (see $out/quasistatic.log)" >&2; status=1; }
if [ $hydraulic -eq 1 ]; then
  launch "$root/deploy/deployments/main-job-hydraulic.json" >hydraulic.log 2>&1 || {
    echo "main-job: the hydraulic run failed (see $out/hydraulic.log)" >&2; status=1; }
  sed -n 's/^\[mission\] //p' hydraulic.log | grep -Ev '^(\[|[0-9]{4}-[0-9]{2}-[0-9]{2}|/)' || true
fi
launch "$root/deploy/deployments/main-job.json" >main-job.log 2>&1 || {
  echo "main-job: the main run failed (see $out/main-job.log)" >&2; status=1; }
bash "$root/tests/dds/clean_shm.sh" 17 18 19 21 >/dev/null  # shared-memory files a killed participant left

# The mission's own printout, then the summary's path last.
# (its log lines, stamped, are in main-job.log; what it prints for people is not)
sed -n 's/^\[mission\] //p' main-job.log | grep -Ev '^(\[|[0-9]{4}-[0-9]{2}-[0-9]{2}|/)' || true
[ -f summary.json ] && echo "$out/summary.json"
exit $status
