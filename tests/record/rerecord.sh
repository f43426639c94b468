#!/usr/bin/env bash
# Re-records the replay tests' recordings in tests/record/data/ from the real processes, in sim time:
#   tests/record/rerecord.sh [BUILD_DIR]        (default: build; needs the targets tt-launch tt-twin tt-ik
#                                                tt-planner tt-mission tt-record tt_replay_regression_test)
# Runs tests/record/rerecord.json with BUILD_DIR/bin/tt-launch (twin, IK, planner, tt-mission with one period
# of eq. 32, planner at 125 Hz, and tt-record beside them on domain 59; about 2 s), replaces data/loop_eq32.mcap
# (about 350 KB) and checks that it holds a complete loop. Re-record when a
# message type, the twin's dynamics or the IK change on purpose; commit the new file with the change that
# explains it (the replay tests then pass against it again).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$(cd "${1:-build}" && pwd)"
launch="${build}/bin/tt-launch"
[[ -x "${launch}" ]] || { echo "rerecord.sh: ${launch} not found; build first (cmake --build ${build})" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "${work}"' EXIT
test_exe="${build}/bin/tt_replay_regression_test"
[[ -x "${test_exe}" ]] || { echo "rerecord.sh: ${test_exe} not found; build tt_replay_regression_test first" >&2; exit 2; }
# A startup race (a setpoint before tt-ik had the rig description, a sample before tt-record matched) can leave
# an incomplete loop; ReplayRecording.IsACompleteSimTimeLoop checks the new file, and a failed attempt is retried.
for attempt in 1 2 3; do
  rm -f "${work}/loop_eq32.mcap"
  # tt-launch resolves the deployment's relative paths against the deployment file; the recording and the
  # mission's summary land in the working directory.
  (cd "${work}" && "${launch}" "${here}/rerecord.json") > "${work}/launch.log" 2>&1 ||
    { cat "${work}/launch.log" >&2; echo "rerecord.sh: the deployment failed (attempt ${attempt})" >&2; continue; }
  [[ -s "${work}/loop_eq32.mcap" ]] || { echo "rerecord.sh: no recording was written" >&2; continue; }
  if TT_REPLAY_RECORDING="${work}/loop_eq32.mcap" "${test_exe}" --gtest_filter='ReplayRecording.*' --gtest_brief=1; then
    mkdir -p "${here}/data"
    mv "${work}/loop_eq32.mcap" "${here}/data/loop_eq32.mcap"
    echo "${here}/data/loop_eq32.mcap: $(stat -c %s "${here}/data/loop_eq32.mcap") bytes"
    exit 0
  fi
  echo "rerecord.sh: attempt ${attempt} recorded an incomplete loop; trying again" >&2
done
echo "rerecord.sh: no complete recording in 3 attempts; data/loop_eq32.mcap left as it was" >&2
exit 1
