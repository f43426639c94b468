#!/usr/bin/env bash
# Issue 7, multi-host: three "hosts" as network namespaces (discovery servers, rig, control), joined by a bridge
# in the servers' namespace, each started as an operator would: `tt-launch --host NAME hosts.json`.
#   1. the eq. 31 goal (2 periods, sim time, scored after the first) runs end to end through tt-mission across
#      the namespaces within 20 um;
#   2. the rig's link is cut for longer than every deadline and the participant lease: the planner aborts the
#      running goal, the rig holds and faults; restored, the rig is seen again, still in fault until a reset,
#      and after a reset and a slow move back to the start eq. 31 succeeds again within 2 mm;
#   3. the primary discovery server is stopped: a participant started afterwards still discovers the rig
#      (through the backup); with the backup stopped too it does not (so discovery really is the servers').
# Every host runs `tt-launch --host NAME hosts.json` (the ds host's launcher runs both discovery servers, the
# rig and control hosts' launchers their processes), all at real-time priority; the tools run by hand on the
# control host (ttctl, tt-mission) take the environment of its folder rendered by `tt-launch --render`.
# Everything it makes (namespaces, links, processes, work folder) is removed on exit, also on failure.
# All addresses live inside the namespaces; the caller's namespace gets no interface, route or address.
# Without root, ip netns or fast-discovery-server it fails, naming what is missing; TT_ALLOW_SKIP=1 makes that a
# skip (77). It ends itself after TT_MULTIHOST_TIMEOUT_S (default 165 s, below ctest's 180).
# usage: multihost_test.sh BIN_DIR SOURCE_DIR     exit 0 pass, 1 fail, 77 skipped (TT_ALLOW_SKIP=1 only)
set -uo pipefail
bin="${1:?usage: multihost_test.sh BIN_DIR SOURCE_DIR}"
src="${2:?usage: multihost_test.sh BIN_DIR SOURCE_DIR}"
tt_test_name=multihost
# shellcheck source=../support/test_script.sh
. "$(dirname "${BASH_SOURCE[0]}")/../support/test_script.sh"
tt_self_timeout "${TT_MULTIHOST_TIMEOUT_S:-165}" "$@"

log() { printf 'multihost: %s\n' "$*" >&2; }
fail() { log "FAIL: $*"; exit 1; }

[ "$(id -u)" -eq 0 ] || tt_missing "root, to create network namespaces (ip netns)"
command -v ip >/dev/null || tt_missing "the ip command (iproute2)"
command -v fast-discovery-server >/dev/null || tt_missing "fast-discovery-server (fastdds-tools)"
probe="tt-mh-$$-probe"
ip netns add "$probe" 2>/dev/null || tt_missing "permission for ip netns add"
ip netns del "$probe"

# The profile's 4 MiB socket buffers are capped at these (deploy/multihost/60-tt-multihost.conf); below them
# the control host drops datagrams in bursts and the figures get worse (the checks still hold).
for key in rmem_max wmem_max; do
  [ "$(cat /proc/sys/net/core/$key)" -ge 4194304 ] || log "note: net.core.$key < 4 MiB: socket buffers capped"
done

tag="tt-mh-$$"
ns_ds="$tag-ds"; ns_rig="$tag-rig"; ns_ctl="$tag-ctl"
work="$(mktemp -d /tmp/tt-multihost.XXXXXX)"
pids=()
status_on_exit=1
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill -TERM -- "-$pid" 2>/dev/null; done
  # A launcher stops its children (each in a group of its own) before it exits: give it the time to.
  for _ in $(seq 60); do
    local alive=0
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -KILL -- "-$pid" 2>/dev/null; done
  for ns in "$ns_ctl" "$ns_rig" "$ns_ds"; do ip netns del "$ns" 2>/dev/null; done
  if [ "$status_on_exit" -eq 0 ]; then rm -rf "$work"; else log "logs kept in $work"; fi
}
trap cleanup EXIT
trap 'log "FAIL: stopped by a signal (own time limit: ${TT_SELF_TIMEOUT:-none} s)"; exit 1' INT TERM

# --- the network: ds carries the bridge (the rig network's switch) and both servers' addresses ------------
net="10.231.0"
for ns in "$ns_ds" "$ns_rig" "$ns_ctl"; do ip netns add "$ns" || fail "ip netns add $ns"; ip -n "$ns" link set lo up; done
ip -n "$ns_ds" link add br0 type bridge || fail "bridge"
ip -n "$ns_ds" addr add "$net.1/24" dev br0
ip -n "$ns_ds" addr add "$net.2/24" dev br0
ip -n "$ns_ds" link set br0 up
attach() {  # attach NS ADDRESS: a veth pair, host side eth0 in NS, switch side port-NAME on br0
  local ns="$1" address="$2" port="port-${1##*-}"
  ip link add "$port" netns "$ns_ds" type veth peer name eth0 netns "$ns" || fail "veth for $ns"
  ip -n "$ns_ds" link set "$port" master br0 up
  ip -n "$ns" addr add "$address/24" dev eth0
  ip -n "$ns" link set eth0 up
}
attach "$ns_rig" "$net.10"
attach "$ns_ctl" "$net.20"

# --- the installation: one hosts file, as on real hosts ------------------------------------------------------
cat > "$work/hosts.json" <<JSON
{
  "name": "mh-test",
  "profile_file": "$src/deploy/profiles/multihost.xml",
  "domain_id": 0,
  "time_base": "sim",
  "mechanism": "$src/deploy/mechanism/paper_rig.json",
  "rig_backend": "twin",
  "discovery_servers": [
    {"name": "primary", "host": "ds", "address": "$net.1", "port": 11811},
    {"name": "backup", "host": "ds", "address": "$net.2", "port": 11812}
  ],
  "hosts": [
    {"name": "ds", "addresses": ["$net.1", "$net.2"]},
    {"name": "rig", "addresses": ["$net.10"],
     "processes": [{"name": "twin", "executable": "tt-twin", "rig": true,
                    "args": ["--actuator", "servo", "--start", "0,0,0.5"]}]},
    {"name": "ctl", "addresses": ["$net.20"],
     "processes": [{"name": "ik", "executable": "tt-ik", "args": ["--mode", "dynamic"]},
                   {"name": "planner", "executable": "tt-planner"}]}
  ]
}
JSON
# The control host's folder, for the tools an operator runs there by hand (its dds.env and profile.xml).
"$bin/tt-launch" --render "$work/hosts" --host ctl "$work/hosts.json" >/dev/null || fail "tt-launch --render"

# Real-time round-robin priority for every process of the installation, as on a rig computer (systemd's
# LimitRTPRIO): with two CPU hogs on 2 cores, the loop otherwise missed the rig's 0.2 s command timeout mid-goal
# (the rig faulted during the first eq. 31) and new participants took 7-9 s to discover the rig.
# TT_MULTIHOST_RT=0 runs them at normal priority.
rt=""
if [ "${TT_MULTIHOST_RT:-1}" != 0 ] && chrt -r 20 true 2>/dev/null; then rt="chrt -r 20"; fi
# run_in NS HOST CMD...: CMD in NS with the environment of HOST's rendered dds.env (what tt-launch gives its children).
run_in() {
  local ns="$1" host="$2"; shift 2
  ip netns exec "$ns" $rt env $(cat "$work/hosts/$host/dds.env") PATH="$bin:$PATH" TT_LOG_LEVEL=warn "$@"
}
launch_host() {  # launch_host NS HOST: HOST's part of the installation, as an operator starts it there
  setsid ip netns exec "$1" $rt env PATH="$bin:$PATH" TT_LOG_LEVEL=warn \
    "$bin/tt-launch" --host "$2" "$work/hosts.json" >"$work/$2.log" 2>&1 &
  pids+=("$!")
  eval "launcher_$2=$!"
}
child_pid() {  # child_pid HOST PROCESS: the pid tt-launch gave PROCESS of HOST (its own process group)
  sed -n "s/.*started $2 (pid \([0-9]*\)).*/\1/p" "$work/$1.log" | tail -1
}
server_running() {  # server_running NAME: it said so and is still alive (one that cannot bind its port exits)
  local pid
  for _ in $(seq 100); do
    pid="$(child_pid ds "discovery-$1")"
    grep -qs "^\[discovery-$1\] ### Server is running" "$work/ds.log" && [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null \
      && return 0
    sleep 0.1
  done
  return 1
}
ctl() { run_in "$ns_ctl" ctl "$@"; }

t0=$(date +%s.%N)
elapsed() { awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}'; }

# The servers' host first, so that the others' clients find them listening (they would retry otherwise).
launch_host "$ns_ds" ds
server_running primary || fail "the primary discovery server did not start: $(cat "$work/ds.log")"
server_running backup || fail "the backup discovery server did not start: $(cat "$work/ds.log")"
launch_host "$ns_rig" rig
launch_host "$ns_ctl" ctl

# --- 1. eq. 31 end to end ----------------------------------------------------------------------------------
ctl ttctl rig state --timeout 20 >"$work/state0.json" || fail "the rig is not seen from the control host"
log "rig discovered across namespaces after $(elapsed) s"
# Bound 20 um: measured 7.74 um in 3 of 3 runs (sim time: the same figure each run; the secure loop gives the
# same 7.74 um). Two periods: tt-mission scores the second, 500 samples at 500 Hz (measured 500 in 3 of 3), and
# itself fails under 450.
ctl tt-mission --goals eq31 --periods 2 --max-error 2e-5 --timeout 20 --out "$work/summary.json" >"$work/mission.log" 2>&1 \
  || { cat "$work/mission.log" >&2; fail "tt-mission eq31 across hosts"; }
jq -e '.trajectories[0].name == "eq31" and .trajectories[0].samples >= 450' "$work/summary.json" >/dev/null \
  || fail "eq. 31 was not scored: $(cat "$work/summary.json")"
log "eq. 31 across hosts: $(jq -c '{e: [.trajectories[0] | .samples, .max_error_m, .rms_error_m], latency_us}' "$work/summary.json")"

# --- 2. cut link ---------------------------------------------------------------------------------------------
# The rig stays enabled after a goal; reset and enable anyway, as an operator starting a session would.
ctl ttctl rig reset --timeout 10 >/dev/null || fail "reset before the cut"
ctl ttctl rig enable --timeout 10 >/dev/null || fail "enable before the cut"
# 50 periods outlast the wait for the cut: the loop runs up to ~10x real time (at real-time priority), and sim
# time stands still once the rig gets no command. 200 took the planner over its 0.5 s rig timeout to
# parameterise on a loaded machine, so that goal aborted before the link was cut; 20 once ended before it.
ctl ttctl goal circle --height 0.5 --periods 50 --wait --timeout 10 >"$work/goal-cut.jsonl" 2>"$work/goal-cut.log" &
goal_pid=$!
for _ in $(seq 100); do grep -q '"executing"' "$work/goal-cut.jsonl" && break; sleep 0.1; done
grep -q '"executing"' "$work/goal-cut.jsonl" || fail "the long goal never executed"
sleep 0.5
kill -0 "$goal_pid" 2>/dev/null || fail "the long goal ended before the cut: $(jq -c '{state, reason}' "$work/goal-cut.jsonl" | tail -1)"
ip -n "$ns_ds" link set port-rig down
log "rig link cut at $(elapsed) s"
sleep 4   # > command timeout 0.2 s, planner rig timeout 0.5 s, deadlines 0.1 s, participant lease 3 s
wait "$goal_pid"; goal_status=$?
[ "$goal_status" -eq 5 ] || fail "the goal did not abort on the cut link (ttctl goal exit $goal_status)"
abort_reason="$(jq -r 'select(.state == "aborted") | .reason' "$work/goal-cut.jsonl" | tail -1)"
# The abort must be the cut's (the rig went quiet), not an early one that happened to give the same exit code.
grep -q "silent\|stalled" <<<"$abort_reason" || fail "the goal aborted, but not for the cut link: $abort_reason"
log "planner aborted: $abort_reason"
ip -n "$ns_ds" link set port-rig up
log "rig link restored at $(elapsed) s"
seen=0
for _ in $(seq 30); do
  if ctl ttctl rig state --timeout 2 >"$work/state-after.json" 2>/dev/null; then seen=1; break; fi
done
if [ "$seen" -ne 1 ]; then
  # Fast DDS 2.9's discovery server can lose a participant that rejoins after an outage: its database logs
  # "Matching unexisting participant" from then on and never matches the rig again (eProsima/Fast-DDS#3544; the
  # server's races are fixed upstream after 2.9, eProsima/Fast-DDS#5780). That, proven in the server's log, is
  # the one cause outside the project this test runs again on, once, within its own time limit.
  if [ -z "${TT_MULTIHOST_RETRIED:-}" ] && grep -q "Matching unexisting participant" "$work/ds.log"; then
    log "RETRY: the discovery server's database lost the rejoined rig ($(grep -c "Matching unexisting participant" \
"$work/ds.log") 'Matching unexisting participant' errors in $work/ds.log, eProsima/Fast-DDS#3544); once more"
    cleanup
    trap - EXIT
    TT_MULTIHOST_RETRIED=1 exec "$0" "$bin" "$src"
  fi
  fail "the rig is not seen again after the link came back"
fi
log "rig seen again at $(elapsed) s: $(jq -c '.state | {mode}' "$work/state-after.json")"
jq -e '.state.mode == "fault"' "$work/state-after.json" >/dev/null || fail "the rig did not fault on the cut (state: $(cat "$work/state-after.json"))"
ctl ttctl rig enable --timeout 3 >/dev/null 2>&1 && fail "ENABLE from FAULT was accepted without a reset"
ctl ttctl rig reset --timeout 10 >/dev/null || fail "reset after the cut"
# The rig held where the cut caught it, mid-circle at 1.3 m/s, and the platform was left swaying on its
# springs: the sim-time twin integrates that settling when it faults (20-37 s of rig time), and the planner
# refuses a goal until the platform is at rest (rig_moving, which --wait-ready sends again). Bring it back to
# the start slowly, as an operator would.
ctl ttctl rig enable --timeout 10 >/dev/null || fail "enable after the reset"
ctl ttctl goal move-to 0,0,0.5 --duration 20 --wait --wait-ready 40 --timeout 10 >"$work/goal-home.jsonl" || fail "move back to the start after the reset"
# Bound 2 mm, not 20 um as before the cut: what is left of the twist the slow move excites still shows
# (measured 0.07..0.59 mm in 5 runs here since the twin settles a held plant; 1.3..2.9 mm before).
ctl tt-mission --goals eq31 --periods 2 --max-error 0.002 --timeout 20 --out "$work/summary-after.json" >"$work/mission-after.log" 2>&1 \
  || { cat "$work/mission-after.log" >&2; fail "eq31 after the link came back and a reset"; }
log "eq. 31 again after reset at $(elapsed) s: $(jq -c '[.trajectories[0] | .samples, .max_error_m, .rms_error_m]' "$work/summary-after.json")"

# --- 3. discovery server failover -------------------------------------------------------------------------
# Every client registered with both servers; with the primary gone, a participant that starts afterwards
# (here a fresh ttctl) learns the rig from the backup alone.
# The primary is stopped under its launcher, which keeps the backup running (one of a redundant pair).
gone() {  # gone PID: waits up to 5 s for PID to end
  for _ in $(seq 50); do kill -0 "$1" 2>/dev/null || return 0; sleep 0.1; done
  return 1
}
ds_primary="$(child_pid ds discovery-primary)"; ds_backup="$(child_pid ds discovery-backup)"
kill -TERM -- "-$ds_primary"
gone "$ds_primary" || fail "the primary discovery server did not stop"
log "primary discovery server stopped at $(elapsed) s"
kill -0 "$ds_backup" 2>/dev/null && kill -0 "$launcher_ds" 2>/dev/null \
  || fail "the ds host's launcher did not keep the backup running after the primary's loss: $(tail -5 "$work/ds.log")"
t_fo=$(date +%s.%N)
ctl ttctl rig state --timeout 10 >"$work/state-backup.json" || fail "a new participant does not discover the rig through the backup"
log "a participant started after the primary's loss discovered the rig through the backup in $(awk -v a="$t_fo" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
kill -TERM -- "-$ds_backup"
gone "$ds_backup" || fail "the backup discovery server did not stop"
# With no server left it has nothing to run: it stops, and says so.
wait "$launcher_ds" 2>/dev/null
grep -q "discovery-backup (pid $ds_backup) died with .*nothing else is running" "$work/ds.log" \
  || fail "the ds host's launcher did not end with its last server: $(tail -3 "$work/ds.log")"
ctl ttctl rig state --timeout 4 >/dev/null 2>&1 && fail "discovered the rig with no discovery server running: discovery is not the servers'"
log "with no server, a new participant discovers nothing (as expected)"

ip link show | grep -q "$tag\|port-rig\|port-ctl" && fail "a link of ours appeared in the caller's namespace"
status_on_exit=0
log "PASS in $(elapsed) s"
