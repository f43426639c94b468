#!/usr/bin/env bash
# tt-view against the live loop: tt-twin, tt-ik and tt-planner (`local` profile, wall clock) with tt-view on
# 127.0.0.1:PORT, started by tt-launch; this script is also the deployment's task, which enables the rig, sends
# an eq. 31 circle and runs one check while the goal runs. The checks compare what tt-view serves with what an
# independent reader (`ttctl echo`) saw of the same samples, matched by header.seq, so they hold whatever the
# goal's fate: on a loaded machine the loop may miss a deadline and fault, and the twin goes on publishing.
#   client  tests/view/js/check_view.js compare: Foxglove's client and decoders against `ttctl echo`
#   abuse   tests/view/js/check_view.js abuse: bad client messages each get their error; the server goes on
#   control tt-view --allow-control; check_view.js control: refused requests get errors, an e-stop sent by a
#           Foxglove client reaches the rig, which `ttctl rig state` then reports in estop
#   latency not a test but a measurement (bench/RESULTS.md, "Live view"): headless Chromium shows the page in
#           real time for 10 s, with CLIENTS (env, default 0) more Foxglove clients subscribed to every
#           channel, and the page's probe gives the RigState stamp-to-drawing latency, p50 and p99 (and a
#           screenshot, view_page.png)
#   page    headless Chromium shows the page for 3 s; what it shows, read back from the page's probe, must
#           match the rig: the centroid drawn and the mode shown are those of
#           the RigState `ttctl echo` printed with the drawn seq; the plots have points up to that sample;
#           a screenshot is kept (view_page.png beside the test's log)
# Usage: view_test.sh CASE BIN_DIR SOURCE_DIR DOMAIN PORT OUT_DIR
# Exit 77 (a skip, with TT_ALLOW_SKIP=1 only) when node, its packages or chromium are missing.
set -euo pipefail
[ "${1:-}" = --task ] && { task=1; shift; } || task=0
case_name="$1" bin="$2" src="$3" domain="$4" port="$5" out="$6"
js="$src/tests/view/js"
url="ws://127.0.0.1:$port"

missing() {
  if [ "${TT_ALLOW_SKIP:-0}" = 1 ]; then echo "view_test: SKIP: $1"; exit 77; fi
  echo "view_test: FAIL: $1 (deploy/setup.sh installs it; TT_ALLOW_SKIP=1 makes this a skip)" >&2
  exit 1
}

# ------------------------------------------------------------------------------------- the task's checks

# tt-view accepts connections once it is up (a bounded wait for a process start, not a retry of a check).
wait_for_view() {
  for _ in $(seq 1 100); do
    (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && return 0
    sleep 0.1
  done
  echo "view_test: tt-view did not answer on 127.0.0.1:$port within 10 s" >&2
  return 1
}

# The checks compare samples, whatever the rig does: an enable or a goal that gets no answer is noted, not a
# failure. (A fresh ttctl lost its request in 3 of 15 runs here, the enable once, the goal twice: sent, never
# answered, nothing in the rig's or the planner's log; likely the discovery race of a new participant on a
# volatile topic, not established.)
start_goal() {
  { "$bin/ttctl" rig enable --timeout 10 >/dev/null &&
    "$bin/ttctl" goal circle --period 2 --periods 30 --wait-ready 10 --timeout 5 >/dev/null; } ||
    echo "view_test: note: the enable or the goal got no answer (exit $?); checking the rig as it is"
}

# Chromium shows the page for `seconds` of real time; then its probe is read over the DevTools protocol
# (tests/view/js/page_probe.js), with a screenshot. (--dump-dom with a virtual-time budget would give the page a
# virtual clock that runs ahead of the samples on a loaded machine.) No sandbox: the tests run as root. A
# profile of its own: a Chromium running with the default one would be handed the URL instead. Niced in the
# test (NICENESS 19): Chromium's start-up takes both cores of a small machine for seconds, which would starve the
# loop into its watchdog faults instead of testing the page; not for the latency (0: a person's browser).
page_probe() {
  local seconds="$1" niceness="$2" devtools=$((port + 1000))
  rm -rf "$out/chromium-profile"
  nice -n "$niceness" chromium --headless --no-sandbox --disable-gpu --user-data-dir="$out/chromium-profile" \
    --window-size=1340,960 --remote-debugging-port="$devtools" "http://127.0.0.1:$port/" 2>"$out/chromium.log" &
  local browser=$!
  nice -n 19 node "$js/page_probe.js" "$devtools" "$seconds" "$out/view_page.png" || true
  kill "$browser"
  wait "$browser" || true
}

check_page() {
  "$bin/ttctl" echo tt/rig/state --duration 120 --timeout 10 >"$out/echo.jsonl" &
  local echo_pid=$! probe seq sample
  probe="$(page_probe 3 19)"
  kill -INT "$echo_pid"
  wait "$echo_pid" || true
  echo "probe: $probe"
  [ -n "$probe" ] || { echo "view_test: no probe from the page (see $out/chromium.log)" >&2; return 1; }
  jq -e '.connected and .messages > 0 and .frames > 0 and .drawn != null' <<<"$probe" >/dev/null ||
    { echo "view_test: the page drew no RigState" >&2; return 1; }
  seq="$(jq -r .drawn.seq <<<"$probe")"
  sample="$(grep -F "\"seq\":$seq,\"stamp_ns\"" "$out/echo.jsonl" || true)"
  [ -n "$sample" ] || { echo "view_test: ttctl echo printed no RigState of seq $seq (the one drawn)" >&2; return 1; }
  # What a person sees: the platform where the rig reported it, the rig's mode, plots up to that sample.
  jq -e --argjson probe "$probe" '
    .position_estimate_base == $probe.drawn.centroid and .mode == $probe.mode
    and ([$probe.plots.length, $probe.plots.force, $probe.plots.tension] | all(.points > 2))
    and (.header.stamp_ns / 1e9 - $probe.plots.length.last_t) as $lag | $lag >= 0 and $lag < 0.05' \
    <<<"$sample" >/dev/null ||
    { echo "view_test: the page does not show RigState $seq as ttctl echo printed it: $sample" >&2; return 1; }
  echo "page: drew RigState seq $seq as ttctl echo printed it; mode $(jq -r .mode <<<"$probe")"
}

# The page in real time for 10 s, CLIENTS more clients beside it; the probe's stamp-to-drawing latency.
measure_latency() {
  local clients="${CLIENTS:-0}"
  [ "$clients" -gt 0 ] && node "$js/subscribe_all.js" "$url" "$clients" 14 >"$out/clients.json" &
  page_probe 10 0 >"$out/probe.json"
  wait
  jq -c --argjson clients "$clients" '{clients: $clients, latency_ms, frames, rig_states: .topics["tt/rig/state"]}' \
    "$out/probe.json"
}

if [ "$task" = 1 ]; then
  wait_for_view
  start_goal
  case "$case_name" in
    client) node "$js/check_view.js" compare "$url" "$bin/ttctl" 100 ;;
    abuse) node "$js/check_view.js" abuse "$url" ;;
    control)
      node "$js/check_view.js" control "$url"
      "$bin/ttctl" rig state --timeout 10 | jq -e '.state.mode == "estop"' >/dev/null ||
        { echo "view_test: ttctl rig state does not report the e-stop sent through tt-view" >&2; exit 1; }
      echo "control: the rig is in estop, as requested through tt-view" ;;
    page) check_page ;;
    latency) measure_latency ;;
  esac
  exit
fi

# --------------------------------------------------------------------------- set-up: what the case needs

case "$case_name" in
  client|abuse|control|latency|page)
    command -v node >/dev/null || missing "node is not installed"
    [ -d "$js/node_modules/@foxglove/ws-protocol" ] || missing "tests/view/js/node_modules (npm ci in tests/view/js)"
    ;;
  *) echo "view_test: unknown case '$case_name' (client, abuse, control, page, latency)" >&2; exit 2 ;;
esac
case "$case_name" in page|latency) command -v chromium >/dev/null || missing "chromium is not installed" ;; esac
command -v jq >/dev/null || missing "jq is not installed"
mkdir -p "$out"
deployment="$out/deployment.json"
view_args='["--listen", "127.0.0.1:'"$port"'"]'
[ "$case_name" = control ] && view_args='["--listen", "127.0.0.1:'"$port"'", "--allow-control"]'
jq -n --arg src "$src" --argjson domain "$domain" --arg port "$port" --arg me "$(realpath "$0")" \
      --arg case "$case_name" --arg bin "$bin" --arg out "$out" --argjson view_args "$view_args" '{
  name: "view-test-\($case)",
  description: "tt-view beside the wall-clock loop; the task runs one check of tests/view/view_test.sh",
  profile_file: "\($src)/deploy/profiles/local.xml", profile: "tt_local", domain_id: $domain, time_base: "wall",
  mechanism: "\($src)/deploy/mechanism/paper_rig.json",
  rig: {backend: "twin", processes: [{name: "twin", executable: "tt-twin", args: ["--actuator", "servo", "--start", "0,0,0.5"]}]},
  processes: [
    {name: "ik", executable: "tt-ik", args: ["--mode", "dynamic"]},
    {name: "planner", executable: "tt-planner"},
    {name: "view", executable: "tt-view", args: $view_args},
    {name: "check", executable: "bash", task: true, start_delay_s: 1.0, args: [$me, "--task", $case, $bin, $src, "\($domain)", $port, $out]}
  ]}' >"$deployment"
exec "$bin/tt-launch" "$deployment"
