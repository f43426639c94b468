#!/usr/bin/env bash
# The cost of tt-view to the control loop (issue 15: "loop latency with 10 clients connected equals the
# latency without"): bench_loop_latency's wall-clock loop run PAIRS times without tt-view and PAIRS times with
# tt-view on the loop's domain and CLIENTS Foxglove clients (tests/view/js/subscribe_all.js) subscribed to every
# channel, alternately, so that the machine's other load falls on both alike. Prints per run the loop's
# setpoint -> command -> state p50/p99 and, with the view, what the clients received and tt-view's CPU time.
# Run it as root inside a private network namespace:
#   unshare --net bash -c 'ip link set lo up && bench/view/view_load.sh build 3 10'
# Usage: [NICE=N] view_load.sh BUILD_DIR [PAIRS=3] [CLIENTS=10]; NICE (default 0): the niceness tt-view and
# the clients run at. DDS domains 226 (ping-pong, unused) and 227 (the loop), TCP port 18790. The logs of a
# failed loop run stay in the work directory, which is then kept.
set -euo pipefail
build="$(realpath "$1")" pairs="${2:-3}" clients="${3:-10}"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
work="$(mktemp -d /tmp/view-load-XXXXXX)"
# run_bench runs in a subshell (process substitution): a failure leaves a mark in the work directory.
trap '[ -e "$work/failed" ] || rm -rf "$work"' EXIT
domain=226 port=18790 nice="${NICE:-0}"

run_bench() {  # $1: label
  "$build/bin/bench_loop_latency" --domain "$domain" --no-pingpong --periods 5 >"$work/$1.log" 2>&1 || {
    touch "$work/failed"
    echo "failed failed"
    return
  }
  read -r p50 p99 < <(awk '/loop setpoint -> command -> state/ {print $(NF-3), $(NF-2)}' "$work/$1.log")
  [ "${p50:-0}" != 0 ] || touch "$work/failed"  # no chain measured: tt-mission's goal failed
  echo "$p50 $p99"
}

printf '%-8s %-5s %10s %10s  %s\n' run view "p50 [us]" "p99 [us]" "clients"
for i in $(seq 1 "$pairs"); do
  read -r p50 p99 < <(run_bench "without-$i")
  printf '%-8s %-5s %10s %10s\n' "$i" no "$p50" "$p99"

  nice -n "$nice" "$build/bin/tt-view" --listen "127.0.0.1:$port" --domain $((domain + 1)) >"$work/view-$i.log" 2>&1 &
  view=$!
  for _ in $(seq 1 100); do (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break; sleep 0.1; done
  # The clients' CPU time (bash's `time`): they share the machine's cores with the loop.
  ( TIMEFORMAT='%U %S'; { time nice -n "$nice" node "$src/tests/view/js/subscribe_all.js" "ws://127.0.0.1:$port" "$clients" 14 \
      >"$work/clients-$i.json"; } 2>"$work/clients-$i.time" ) &
  load=$!
  sleep 1  # the clients connected and subscribed before the loop starts
  read -r p50 p99 < <(run_bench "with-$i")
  wait "$load"
  cpu="$(awk '{printf "%.1f", ($14 + $15) / 100}' "/proc/$view/stat")"
  kill -INT "$view"
  wait "$view" || true
  printf '%-8s %-5s %10s %10s  %s; CPU over 14 s: tt-view %s s, the clients %s s; slow-client reports: %s\n' \
    "$i" yes "$p50" "$p99" "$(jq -c '{messages, MB: (.bytes / 1e6 | floor), per_client_msg_s}' "$work/clients-$i.json")" \
    "$cpu" "$(awk '{printf "%.1f", $1 + $2}' "$work/clients-$i.time")" "$(grep -c 'dropped since' "$work/view-$i.log" || true)"
done
bash "$src/tests/dds/clean_shm.sh" "$domain" $((domain + 1)) >/dev/null
[ -e "$work/failed" ] && echo "a loop run failed: its logs are in $work"
exit 0
