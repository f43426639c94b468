#!/usr/bin/env bash
# Re-records the replay tests' recordings in tests/record/data/ from the real processes, in sim time:
#   tests/record/rerecord.sh [BUILD_DIR]        (default: build; needs the targets tt-launch tt-twin tt-ik
#                                                tt-planner tt-mission tt-record tt_replay_regression_test)
# Runs tests/record/rerecord.json with BUILD_DIR/bin/tt-launch (twin, IK, planner, tt-mission with one period
# of eq. 32, planner at 125 Hz, and tt-record beside them on domain 59; about 2 s), replaces data/loop_eq32.mcap
# (about 350 KB) once the new file passes ReplayRecording.*: a complete loop (every setpoint answered by a
# command, every command by a state) that tracks within the main job's bounds (0.1 mm, the rig's force range,
# no top-cable tension below the rig's least; see ReplayRecording.TracksWithinTheMainJobsBounds). A recording
# that fails is refused and the checked-in one left as it was: what is wrong with it is printed, and nothing is
# run again (an incomplete or inaccurate loop is a fault to find, not a draw to repeat). Re-record when a
# message type, the twin's dynamics or the IK change on purpose; commit the new file with the change that
# explains it (the replay tests then pass against it again).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$(cd "${1:-build}" && pwd)"
launch="${build}/bin/tt-launch"
[[ -x "${launch}" ]] || { echo "rerecord.sh: ${launch} not found; build first (cmake --build ${build})" >&2; exit 2; }
test_exe="${build}/bin/tt_replay_regression_test"
[[ -x "${test_exe}" ]] ||
  { echo "rerecord.sh: ${test_exe} not found; build tt_replay_regression_test first" >&2; exit 2; }

work="$(mktemp -d "${TMPDIR:-/tmp}/tt-rerecord.XXXXXX")"
trap 'rm -rf "${work}"' EXIT
# tt-launch resolves the deployment's relative paths against the deployment file; the recording and the
# mission's summary land in the working directory.
if ! (cd "${work}" && "${launch}" "${here}/rerecord.json") > "${work}/launch.log" 2>&1; then
  cat "${work}/launch.log" >&2
  echo "rerecord.sh: the deployment failed; data/loop_eq32.mcap left as it was" >&2
  exit 1
fi
[[ -s "${work}/loop_eq32.mcap" ]] || { echo "rerecord.sh: no recording was written" >&2; exit 1; }
if ! TT_REPLAY_RECORDING="${work}/loop_eq32.mcap" "${test_exe}" --gtest_filter='ReplayRecording.*' --gtest_brief=1; then
  echo "rerecord.sh: the new recording is incomplete or outside the main job's bounds (above); data/loop_eq32.mcap" \
       "left as it was" >&2
  exit 1
fi
mkdir -p "${here}/data"
mv "${work}/loop_eq32.mcap" "${here}/data/loop_eq32.mcap"
echo "${here}/data/loop_eq32.mcap: $(stat -c %s "${here}/data/loop_eq32.mcap") bytes"
