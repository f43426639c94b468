#!/usr/bin/env bash
# tt-calibrate end to end (label dds): the servo twin on the off-nominal test rig (test_rig.json), sensor noise
# on, driven by tt-planner and tt-ik in sim time and recorded by tt-record, once along eq. 31 (the fit) and once
# along eq. 32 (the validation, a trajectory the fit never sees). tt-calibrate, starting from the nominal paper
# rig and never reading tt/twin/truth, must recover the test rig's values within the issue's tolerances, and the
# calibrated model must predict the eq. 32 run's forces at least 10 times better than the nominal one. The oracle
# is test_rig.json, the file the twin was started with.
# usage: calibrate_e2e.sh BIN_DIR OUTPUT_DIR PREDICTION_CHECK
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="$1"
out="$2"
check="$3"
mkdir -p "$out"
cd "$out"
rm -f fit.mcap validate.mcap report.json calibrated.json
# No run is started again: a loop that does not answer its goal is a failure of ours (the main job's test runs
# the same loop once).
for run in fit validate; do
  code=0
  "$bin/tt-launch" "$here/calibrate_$run.json" >"$run-launch.log" 2>&1 || code=$?
  if [ "$code" -ne 0 ]; then
    echo "FAIL: the $run run did not complete (exit $code; tail of $out/$run-launch.log):"
    tail -30 "$run-launch.log"
    exit 1
  fi
done
status=0
"$bin/tt-calibrate" fit.mcap --nominal "$here/../../deploy/mechanism/paper_rig.json" --validate validate.mcap \
  --report report.json --rig-out calibrated.json 2>&1 | tee calibrate.log || status=$?
[ "$status" -eq 0 ] || { echo "FAIL: tt-calibrate exited $status"; cat report.json 2>/dev/null; exit 1; }

# The truth, from the test rig file: name, true value, relative tolerance (issue 14: stiffness 0.5 %, mass 1 %,
# damping 10 %, gains 5 %).
truth="$(jq -c '.mechanism as $m | .model as $x | [
  ["spring_stiffness_0", ($m.k * $x.spring_stiffness_scale[0]), 0.005],
  ["spring_stiffness_1", ($m.k * $x.spring_stiffness_scale[1]), 0.005],
  ["spring_stiffness_2", ($m.k * $x.spring_stiffness_scale[2]), 0.005],
  ["spring_damping", $m.spring_damping, 0.10],
  ["mass", ($m.platform.mass + $x.payload_mass), 0.01],
  ["servo_stiffness", $x.actuator.servo.k_a, 0.05],
  ["servo_damping", $x.actuator.servo.c_a, 0.05]]' "$here/test_rig.json")"
failed=0
while read -r name true_value tolerance; do
  read -r estimate std < <(jq -r --arg n "$name" '.parameters[] | select(.name == $n) | "\(.estimate) \(.std)"' report.json)
  ok="$(jq -n --argjson e "$estimate" --argjson t "$true_value" --argjson tol "$tolerance" \
        'if (($e - $t) | fabs) <= $tol * $t then "ok" else "FAIL" end')"
  printf '%-20s true %-10s estimate %-12s std %-12s tolerance %s %s\n' "$name" "$true_value" "$estimate" "$std" \
    "$tolerance" "$ok"
  [ "$ok" = '"ok"' ] || failed=1
done < <(jq -r '.[] | "\(.[0]) \(.[1]) \(.[2])"' <<<"$truth")
echo "tt-calibrate's own validation (against the noisy measurements): $(jq -c .validation report.json)"
# The 10x of issue 14, scored against the truth (tt/twin/truth: the oracle, never tt-calibrate's input).
"$check" validate.mcap "$here/../../deploy/mechanism/paper_rig.json" calibrated.json 10 || failed=1
# The calibrated rig file carries what was found in its model section (tt-twin and the emulator read it).
jq -e '.model.spring_stiffness_scale | length == 3' calibrated.json >/dev/null || { echo "FAIL: no model section"; failed=1; }
[ "$failed" -eq 0 ] && echo "PASS"
exit "$failed"
