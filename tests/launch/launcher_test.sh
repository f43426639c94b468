#!/usr/bin/env bash
# tt-launch against plain shell processes (no DDS): output prefixing, a child that dies stops the rest and
# is named with its status, a successful task ends the deployment with 0, Ctrl-C stops everyone cleanly,
# start_delay_s delays a start (and a Ctrl-C during the delay), a host without the rig runs its processes, and
# a malformed or empty file is refused with the field named.
# It ends itself after 110 s (ctest's TIMEOUT is 120), removing its folder on every exit.
set -u
launch="$1"
. "$(dirname "${BASH_SOURCE[0]}")/../support/test_script.sh"
tt_self_timeout 110 "$@"
work="$(mktemp -d "${TMPDIR:-/tmp}/tt-launcher-test.XXXXXX")"
trap 'rm -rf "$work"' EXIT
trap 'echo "launcher_test: FAIL: stopped by a signal (own time limit 110 s)" >&2; exit 1' INT TERM
echo '<profiles/>' > "$work/p.xml"
failures=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; failures=$((failures + 1)); fi; }

deployment() {  # $1 = file, $2 = JSON of the extra processes
  cat > "$1" <<JSON
{"name": "t", "profile_file": "p.xml", "profile": "local", "domain_id": 3,
 "rig": {"backend": "twin", "processes": [{"name": "sleeper", "executable": "sleep", "args": ["30"]}]},
 "processes": [$2]}
JSON
}

# A child that dies: the launcher names it, stops the sleeper, and fails.
deployment "$work/dies.json" '{"name": "dier", "executable": "sh", "args": ["-c", "echo hello; sleep 0.3; exit 3"]}'
out="$(timeout 20 "$launch" "$work/dies.json" 2>&1)"; rc=$?
check "a dying child makes the launcher fail" '[ $rc -eq 1 ]'
check "output is prefixed with the process name" 'grep -q "^\[dier\] hello$" <<<"$out"'
check "the dead child is named with its exit status" 'grep -q "dier (pid [0-9]*) died with exit status 3" <<<"$out"'
check "the others are stopped" 'grep -q "sleeper ended with killed by signal" <<<"$out"'

# A task that succeeds ends the deployment with 0; the environment carries the deployment's settings.
deployment "$work/task.json" '{"name": "job", "executable": "sh", "args": ["-c", "echo domain=$TT_DOMAIN_ID profile=$TT_DDS_PROFILE; exit 0"], "task": true}'
out="$(timeout 20 "$launch" "$work/task.json" 2>&1)"; rc=$?
check "a successful task ends the deployment with 0" '[ $rc -eq 0 ]'
check "children get the domain id and profile" 'grep -q "^\[job\] domain=3 profile=local$" <<<"$out"'

# A failing task's status is the launcher's.
deployment "$work/taskfail.json" '{"name": "job", "executable": "sh", "args": ["-c", "exit 4"], "task": true}'
timeout 20 "$launch" "$work/taskfail.json" >/dev/null 2>&1; rc=$?
check "a failing task's status is returned" '[ $rc -eq 4 ]'

# SIGINT (Ctrl-C) stops all children and returns 0 when they exit cleanly.
deployment "$work/int.json" '{"name": "trap", "executable": "sh", "args": ["-c", "trap \"echo bye; exit 0\" TERM; echo ready; while true; do sleep 0.05; done"]}'
sed -i 's/"executable": "sleep", "args": \["30"\]/"executable": "sh", "args": ["-c", "trap \\"exit 0\\" TERM; while true; do sleep 0.05; done"]/' "$work/int.json"
timeout 20 "$launch" "$work/int.json" > "$work/int.out" 2>&1 & pid=$!
# Signal only once the children run (a loaded machine may take a while to start them).
for _ in $(seq 200); do grep -qs "^\[trap\] ready$" "$work/int.out" && break; sleep 0.05; done
kill -INT $pid; wait $pid; rc=$?
check "Ctrl-C stops everything with status 0" '[ $rc -eq 0 ]'
check "children saw the stop" 'grep -q "^\[trap\] bye$" "$work/int.out"'

# start_delay_s: a process starts that long after the previous one; a Ctrl-C during the wait stops at once and
# the delayed process never starts.
deployment "$work/delay.json" '{"name": "late", "executable": "sh", "start_delay_s": 0.6, "task": true, "args": ["-c", "echo started"]}'
sed -i 's/"executable": "sleep", "args": \["30"\]/"executable": "sh", "args": ["-c", "echo ready; trap \\"exit 0\\" TERM; while true; do sleep 0.05; done"]/' "$work/delay.json"
out="$(timeout 20 "$launch" "$work/delay.json" 2>&1)"; rc=$?
t_first="$(sed -n 's/^\[\([0-9:.]*\)\] \[tt-launch\] \[info\] started sleeper.*/\1/p' <<<"$out")"
t_late="$(sed -n 's/^\[\([0-9:.]*\)\] \[tt-launch\] \[info\] started late.*/\1/p' <<<"$out")"
secs() { awk -F: '{print $1 * 3600 + $2 * 60 + $3}' <<<"$1"; }
check "a delayed process runs" '[ $rc -eq 0 ] && grep -q "^\[late\] started$" <<<"$out"'
check "... start_delay_s after the previous one" \
  'awk -v a="$(secs "$t_first")" -v b="$(secs "$t_late")" "BEGIN{exit !(b - a >= 0.55 && b - a < 5)}"'
sed -i 's/"start_delay_s": 0.6/"start_delay_s": 30/' "$work/delay.json"
timeout 20 "$launch" "$work/delay.json" > "$work/delay.out" 2>&1 & pid=$!
for _ in $(seq 200); do grep -qs "^\[sleeper\] ready$" "$work/delay.out" && break; sleep 0.05; done
t0=$(date +%s.%N); kill -INT $pid; wait $pid; rc=$?; t1=$(date +%s.%N)
check "Ctrl-C during a start delay stops at once" '[ $rc -eq 0 ] && awk -v a="$t0" -v b="$t1" "BEGIN{exit !(b - a < 3)}"'
check "... and the delayed process never starts" '! grep -q "started late" "$work/delay.out"'

# A missing executable is a failure, not a hang.
deployment "$work/missing.json" '{"name": "ghost", "executable": "/nonexistent/tt-ghost"}'
out="$(timeout 20 "$launch" "$work/missing.json" 2>&1)"; rc=$?
check "a missing executable fails the launch" '[ $rc -ne 0 ] && grep -q "ghost" <<<"$out"'

# A host without the rig (a control or operator host of a multi-host installation): its processes run,
# with the deployment's settings but no rig backend, not even one inherited from the caller.
cat > "$work/norig.json" <<'JSON'
{"name": "ctl", "profile_file": "p.xml", "profile": "tt_multihost", "domain_id": 5,
 "processes": [{"name": "job", "executable": "sh", "task": true,
                "args": ["-c", "echo domain=$TT_DOMAIN_ID profile=$TT_DDS_PROFILE backend=${TT_RIG_BACKEND-unset}"]}]}
JSON
out="$(TT_RIG_BACKEND=twin timeout 20 "$launch" "$work/norig.json" 2>&1)"; rc=$?
check "a deployment without a rig runs its processes" '[ $rc -eq 0 ]'
check "... with the deployment's settings and no rig backend" 'grep -q "^\[job\] domain=5 profile=tt_multihost backend=unset$" <<<"$out"'
check "... and says there is no rig on this host" 'grep -q "no rig on this host" <<<"$out"'

# A file with neither a rig nor processes would start nothing: refused.
echo '{"profile_file": "p.xml", "profile": "local", "domain_id": 1, "processes": []}' > "$work/empty.json"
out="$("$launch" "$work/empty.json" 2>&1)"; rc=$?
check "a deployment with nothing to start is refused" '[ $rc -eq 2 ] && grep -q "start nothing" <<<"$out"'

# Malformed files name what is wrong.
echo '{"profile_file": "p.xml", "profile": "local", "domain_id": "x", "rig": {}}' > "$work/bad.json"
out="$("$launch" --dry-run "$work/bad.json" 2>&1)"; rc=$?
check "a bad domain id is named" '[ $rc -eq 2 ] && grep -q "domain_id" <<<"$out"'
echo '{not json' > "$work/bad2.json"
out="$("$launch" --dry-run "$work/bad2.json" 2>&1)"; rc=$?
check "non-JSON is refused" '[ $rc -eq 2 ] && grep -q "not valid JSON" <<<"$out"'

echo "$failures failure(s)"
[ $failures -eq 0 ]
