#!/usr/bin/env bash
# run_fuzzer.sh FUZZER ARTIFACT_PREFIX SECONDS CORPUS SEEDS: one bounded libFuzzer run (-timeout=2: an input
# taking longer is a hang) and its figures on one line, `fuzz NAME: N inputs tried, C crashes, H hangs`.
# libFuzzer stops at its first finding and writes it (crash-*, timeout-*, leak-*, oom-*) under ARTIFACT_PREFIX:
# the status is then non-zero and the line counts it. New inputs go into CORPUS; SEEDS (checked in) is read only.
set -uo pipefail
fuzzer="$1" prefix="$2" seconds="$3" corpus="$4" seeds="$5"
name="$(basename "$fuzzer")"
mkdir -p "$prefix" "$corpus"
log="$(mktemp)"
# libFuzzer ends without running static destructors: a harness's temporary files go into a folder of this run.
scratch="$(mktemp -d)"
trap 'rm -rf "$log" "$scratch"' EXIT
before="$(ls "$prefix" | wc -l)"
TMPDIR="$scratch" "$fuzzer" -max_total_time="$seconds" -timeout=2 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
  -artifact_prefix="$prefix" "$corpus" "$seeds" >"$log" 2>&1
status=$?
tail -n 40 "$log"
runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)"
[ -n "$runs" ] || runs="$(sed -n 's/^#\([0-9]*\).*/\1/p' "$log" | tail -n 1)"
new="$(ls -t "$prefix" | head -n $(( $(ls "$prefix" | wc -l) - before )))"
crashes="$(grep -c -E '^(crash|leak|oom|deadly)-' <<<"$new")"
hangs="$(grep -c '^timeout-' <<<"$new")"
echo "fuzz $name: ${runs:-0} inputs tried, $crashes crashes, $hangs hangs (${seconds} s, status $status)"
[ -n "$new" ] && echo "fuzz $name: findings in $prefix: $new"
[ "$status" -eq 0 ] && [ -n "$runs" ] && [ "$runs" -gt 0 ]
