# Sourced by the shell tests: their own time limit below ctest's TIMEOUT, strictness about what they need, and
# evidence of a cause outside the project for the few places that may run something again.
#
#   tt_self_timeout SECONDS "$@"   first thing in a script: re-runs it under `timeout SECONDS`, so that it ends
#                                  (and its EXIT trap cleans up) before ctest would kill it without a word
#   tt_missing WHAT                a prerequisite is not here: exit 77 (a skip) only with TT_ALLOW_SKIP=1,
#                                  otherwise a failure naming WHAT (under CI=true, in tests/run.sh, by default)
#   tt_udp_receive_errors          the kernel's UDP InErrors + RcvbufErrors of this network namespace
#   tt_retry_cause BEFORE          evidence of a cause outside the project since BEFORE (a tt_udp_receive_errors
#                                  figure), empty when there is none; a retry prints `RETRY: cause` with it

tt_self_timeout() {
  local seconds="$1"; shift
  if [ -z "${TT_SELF_TIMEOUT:-}" ]; then
    # timeout puts the script in a process group of its own and signals that group: the foreground child ends,
    # then the script's TERM trap runs its EXIT trap. Processes the script started with setsid are its trap's.
    TT_SELF_TIMEOUT="$seconds" exec timeout --kill-after=10 "$seconds" "$0" "$@"
  fi
}

tt_missing() {
  if [ "${TT_ALLOW_SKIP:-0}" = 1 ]; then
    printf '%s: SKIPPED: %s\n' "${tt_test_name:-test}" "$*" >&2
    exit 77
  fi
  printf '%s: FAIL: cannot run, missing: %s (TT_ALLOW_SKIP=1 turns this into a skip)\n' "${tt_test_name:-test}" "$*" >&2
  exit 1
}

tt_udp_receive_errors() {
  awk '/^Udp:/ { if (!h) { for (i = 2; i <= NF; i++) n[i] = $i; h = 1 } else {
         for (i = 2; i <= NF; i++) if (n[i] == "InErrors" || n[i] == "RcvbufErrors") s += $i; print s + 0; exit } }' \
    /proc/net/snmp
}

tt_retry_cause() {
  local before="$1" now
  now="$(tt_udp_receive_errors)"
  [ "$now" -gt "$before" ] &&
    echo "kernel UDP receive errors +$((now - before)) (/proc/net/snmp InErrors + RcvbufErrors: $before -> $now)"
  return 0
}
