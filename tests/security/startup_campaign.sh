#!/usr/bin/env bash
# Counts the secure profile's two intermittent faults (deploy/security/README.md, "Start-up key exchange and
# stalls"): runs the secure main job (tt-launch, deploy/deployments/main-job-secure.json, eq. 31 in sim time)
# RUNS times, each in a network namespace of its own, and classifies every run from its own logs and summary:
#   ok        the goal succeeded and no setpoint -> state turn took 0.1 s or more
#   keymat    the run failed and an endpoint pair had not got its keys: tt-mission gave up on a loop that was
#             never ready (tt-ik without RigDescription, the planner without tt-ik's Health), tt-ik had no
#             RigDescription, or the planner no RigState ("the rig has been silent")
#   stall     the goal succeeded but one loop turn took >= 0.1 s (latency_us.max), or the sim-time loop
#             stalled ("the loop stalled")
#   fault     wall clock: the goal aborted on a rig fault (the twin's command timeout or cable slack after late
#             commands); the reason says how many ticks the twin itself skipped (CPU, not DDS)
#   other     anything else (the log is kept)
# Each run also reports the UDP datagrams the kernel dropped in the namespace (receive buffer full).
# One JSON line per run on stdout, then a summary line. Not a ctest test (it takes minutes): a measuring tool.
#
# usage: startup_campaign.sh BIN_DIR SOURCE_DIR DOMAIN_ID RUNS [JQ_FILTER]
#   JQ_FILTER (optional) is applied to the deployment after the campaign's own edits, to try a change, e.g.
#   '(.processes[] | select(.name != "mission") | .start_delay_s) = 1'
# Environment: TT_CAMPAIGN_PERIODS (eq. 31 periods, default 1), TT_CAMPAIGN_KEEP=1 keeps every run's logs,
# TT_CAMPAIGN_LOAD=N runs N busy loops (sha256sum of /dev/zero) beside the job, for "under load";
# TT_CAMPAIGN_HEARTBEAT_NS=NS sets every writer profile's heartbeat period in the campaign's secure.xml.
set -uo pipefail
bin="${1:?usage: startup_campaign.sh BIN_DIR SOURCE_DIR DOMAIN_ID RUNS [JQ_FILTER]}"
src="${2:?usage: startup_campaign.sh BIN_DIR SOURCE_DIR DOMAIN_ID RUNS [JQ_FILTER]}"
domain="${3:?usage: startup_campaign.sh BIN_DIR SOURCE_DIR DOMAIN_ID RUNS [JQ_FILTER]}"
runs="${4:?usage: startup_campaign.sh BIN_DIR SOURCE_DIR DOMAIN_ID RUNS [JQ_FILTER]}"
extra="${5:-.}"
periods="${TT_CAMPAIGN_PERIODS:-1}"

log() { printf 'campaign: %s\n' "$*" >&2; }
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { log "RUNS must be a positive integer, got '$runs'"; exit 2; }
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || { log "DOMAIN_ID must be 0..232, got '$domain'"; exit 2; }
[ -x "$bin/tt-launch" ] || { log "no tt-launch in $bin"; exit 2; }
# A filter that does not compile fails here; one that only fails on a document without our fields does not.
jq -n "try ($extra) catch null" >/dev/null || { log "JQ_FILTER does not parse: $extra"; exit 2; }

if [ "${TT_CAMPAIGN_NETNS:-}" != inside ]; then
  [ "$(id -u)" -eq 0 ] || { log "needs root for a private network namespace (unshare --net)"; exit 2; }
  exec unshare --net bash -c 'ip link set lo up && TT_CAMPAIGN_NETNS=inside exec "$0" "$@"' "$0" "$@"
fi

work="$(mktemp -d /tmp/tt-campaign.XXXXXX)"
load_pids=()
cleanup() {
  local pid
  for pid in "${load_pids[@]}"; do kill "$pid" 2>/dev/null; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM
log "work folder $work"

"$src/deploy/security/make-keystore.sh" "$work/ks" --processes twin,ik,planner,mission --domains "$domain-$domain" \
  >"$work/ks.log" 2>&1 || { cat "$work/ks.log" >&2; exit 1; }

if [ -n "${TT_CAMPAIGN_HEARTBEAT_NS:-}" ]; then
  # Reliable repair timing: a lost datagram of a reliable topic is repaired at the writer's next heartbeat.
  [[ "$TT_CAMPAIGN_HEARTBEAT_NS" =~ ^[1-9][0-9]{6,8}$ ]] || { log "TT_CAMPAIGN_HEARTBEAT_NS: 1000000..999999999"; exit 2; }
  sed -i "s|<heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>|<heartbeatPeriod><sec>0</sec><nanosec>$TT_CAMPAIGN_HEARTBEAT_NS</nanosec></heartbeatPeriod>|" "$work/ks/secure.xml"
  log "heartbeat period of every writer profile: $TT_CAMPAIGN_HEARTBEAT_NS ns ($(grep -c "<nanosec>$TT_CAMPAIGN_HEARTBEAT_NS<" "$work/ks/secure.xml") profiles)"
fi

for _ in $(seq "${TT_CAMPAIGN_LOAD:-0}"); do
  sha256sum /dev/zero >/dev/null &
  load_pids+=("$!")
done

# This namespace's UDP receive-buffer overflows and receive errors (a datagram dropped by the kernel before
# Fast DDS saw it): "RcvbufErrors InErrors" from /proc/net/snmp, which is per network namespace.
udp_errors() { awk '$1 == "Udp:" && $2 ~ /^[0-9]+$/ { print $6, $4 }' /proc/net/snmp; }

declare -A count=([ok]=0 [keymat]=0 [stall]=0 [fault]=0 [other]=0)
for run in $(seq "$runs"); do
  dir="$work/run-$run"
  mkdir -p "$dir"
  jq --arg pf "$work/ks/secure.xml" --argjson domain "$domain" --arg mech "$src/deploy/mechanism/paper_rig.json" \
     --arg summary "$dir/summary.json" --arg periods "$periods" '
      .profile_file = $pf | .domain_id = $domain | .mechanism = $mech
      | (.processes[] | select(.name == "mission") | .args) = ["--goals", "eq31", "--periods", $periods, "--out", $summary]' \
     "$src/deploy/deployments/main-job-secure.json" | jq "$extra" >"$dir/deployment.json" || exit 1
  udp_before="$(udp_errors)"
  t0=$(date +%s.%N)
  timeout 200 "$bin/tt-launch" "$dir/deployment.json" >"$dir/launch.log" 2>&1
  rc=$?
  udp_after="$(udp_errors)"
  seconds=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  max_us=null
  [ -f "$dir/summary.json" ] && max_us="$(jq '.latency_us.max // null' "$dir/summary.json")"
  reason=""
  # A run that succeeded is ok or a stall by its own figures, whatever it logged on the way (tt-ik rejects
  # setpoints that come before its RigDescription, the planner refuses goals until tt-ik is ready: both are
  # retried and normal at start-up).
  known='the loop was not ready within|no RigDescription received yet|the rig has been silent|no IK service ready'
  if [ "$rc" -eq 0 ] && [ "$max_us" != null ]; then
    if awk -v m="$max_us" 'BEGIN { exit !(m >= 100000) }'; then class=stall; reason="a turn of $max_us us"; else class=ok; fi
  elif grep -q 'the loop stalled' "$dir/launch.log"; then
    class=stall; reason="the loop stalled"
  elif grep -q 'the rig is in fault' "$dir/launch.log"; then
    # Wall clock: the twin faulted (command timeout, or slack after late commands); say whether the twin
    # itself fell behind real time, which is CPU, not DDS.
    class=fault
    reason="$(grep -Eo 'the rig is in fault: [^"]{0,50}' "$dir/launch.log" | head -1)"
    grep -q 'ticks skipped' "$dir/launch.log" && reason="$reason; the twin skipped $(grep -Eo '[0-9]+ ticks skipped' "$dir/launch.log" | awk '{ n += $1 } END { print n }') ticks"
  elif grep -Eq "$known" "$dir/launch.log"; then
    class=keymat
    reason="$(grep -Eo "($known)[^\"]{0,60}" "$dir/launch.log" | tail -1)"
  else
    class=other; reason="exit $rc"
  fi
  count[$class]=$((count[$class] + 1))
  # Healing (services/dds) says so at warning level; count it, so a cure shows up as healed, not as ok.
  healed="$(grep -c 'recreating' "$dir/launch.log")"
  jq -cn --argjson run "$run" --arg class "$class" --arg reason "$reason" --argjson rc "$rc" --argjson max_us "$max_us" \
     --argjson seconds "$seconds" --argjson healed "$healed" \
     --argjson rcvbuf "$(( ${udp_after% *} - ${udp_before% *} ))" --argjson inerr "$(( ${udp_after#* } - ${udp_before#* } ))" \
     '{run: $run, class: $class, reason: $reason, exit: $rc, max_latency_us: $max_us, seconds: $seconds, healed: $healed,
       udp_rcvbuf_errors: $rcvbuf, udp_in_errors: $inerr}'
  if [ "$class" = ok ] && [ "${TT_CAMPAIGN_KEEP:-0}" != 1 ]; then rm -rf "$dir"; fi
done
jq -cn --argjson runs "$runs" --argjson ok "${count[ok]}" --argjson keymat "${count[keymat]}" \
   --argjson stall "${count[stall]}" --argjson fault "${count[fault]}" --argjson other "${count[other]}" --arg filter "$extra" --arg work "$work" \
   --argjson load "${TT_CAMPAIGN_LOAD:-0}" \
   '{summary: {runs: $runs, ok: $ok, keymat: $keymat, stall: $stall, fault: $fault, other: $other, load: $load, filter: $filter, logs: $work}}'
