#!/usr/bin/env bash
# Runs a command that must fail in one particular way: exit status CODE and a line of its output matching
# REGEX (grep -E). Any other outcome (success, another status, a signal, the right status for another reason)
# fails, and the command's output is shown.
# The command gets TT_EXPECT_EXIT_TIMEOUT_S (default 100 s, below the 120 s ctest gives its tests here), then
# SIGTERM: a hang is a failure of its own (status 124), not ctest's kill.
# usage: expect_exit.sh CODE REGEX COMMAND [ARGS...]
set -uo pipefail
code="${1:?usage: expect_exit.sh CODE REGEX COMMAND [ARGS...]}"
regex="${2:?usage: expect_exit.sh CODE REGEX COMMAND [ARGS...]}"
shift 2
out="$(mktemp "${TMPDIR:-/tmp}/tt-expect-exit.XXXXXX")"
trap 'rm -f "$out"' EXIT
timeout --kill-after=10 "${TT_EXPECT_EXIT_TIMEOUT_S:-100}" "$@" >"$out" 2>&1
status=$?
if [ "$status" -ne "$code" ] || ! grep -Eq -- "$regex" "$out"; then
  cat "$out"
  echo "expect_exit: '$1' ended with status $status (expected $code) and the output $(grep -Eq -- "$regex" "$out" \
    && echo matches || echo 'does not match') /$regex/" >&2
  exit 1
fi
grep -E -- "$regex" "$out" | head -3
echo "expect_exit: status $status as expected"
