#!/usr/bin/env bash
# The hosts of a multi-host installation (deploy/multihost/hosts.json):
#   - `tt-launch --render` writes per-host folders whose deployments tt-launch takes: the rig host's (with its
#     rig section) and the control and operator hosts' (without one) each list exactly their own processes; a
#     host that only carries discovery servers gets no deployment, just its scripts; two servers that could not
#     both bind their port are refused with the field named;
#   - `tt-launch --host NAME` runs one host: --dry-run lists its discovery server(s) first, then its processes,
#     and the rendered profile; a real run (with a stand-in fast-discovery-server, no DDS needed) starts the
#     servers before the clients with the host's environment, keeps the others running when one of two servers
#     dies, and removes its runtime folder on exit; without --host it refuses and lists the hosts.
# usage: multihost_hosts_test.sh TT_LAUNCH SOURCE_DIR
# It ends itself after 55 s (ctest's TIMEOUT is 60), removing its folder on every exit.
set -u
launch="$1"
src="$2"
. "$(dirname "${BASH_SOURCE[0]}")/../support/test_script.sh"
tt_self_timeout 55 "$@"
work="$(mktemp -d "${TMPDIR:-/tmp}/tt-multihost-hosts-test.XXXXXX")"
trap 'rm -rf "$work"' EXIT
trap 'echo "multihost_hosts_test: FAIL: stopped by a signal (own time limit 55 s)" >&2; exit 1' INT TERM
export XDG_RUNTIME_DIR="$work/run"   # where --host renders (and --dry-run keeps) the host's profile
mkdir -p "$XDG_RUNTIME_DIR"
failures=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; failures=$((failures + 1)); fi; }

# The example installation as shipped (paths made absolute), plus a fourth host that carries only the backup
# discovery server.
jq --arg dir "$src/deploy/multihost" '
    .profile_file = ($dir + "/" + .profile_file) | .mechanism = ($dir + "/" + .mechanism)
  | .hosts += [{"name": "ds2", "addresses": ["10.231.0.40"]}]
  | .discovery_servers[1] += {"host": "ds2", "address": "10.231.0.40"}' \
  "$src/deploy/multihost/hosts.json" > "$work/hosts.json"
out="$("$launch" --render "$work/out" "$work/hosts.json" 2>"$work/render.err")"; rc=$?
check "tt-launch --render renders the installation" '[ $rc -eq 0 ]'
check "... and prints every host's folder" '[ "$out" = "$(printf "%s\n" "$work/out/rig" "$work/out/ctl" "$work/out/ops" "$work/out/ds2")" ]'

dry() { "$launch" --dry-run "$work/out/$1/deployment.json" 2>"$work/$1.err"; }
out="$(dry rig)"; rc=$?
check "the rig host's deployment is accepted" '[ $rc -eq 0 ]'
check "the rig host runs the bridge only" '[ "$out" = "bridge: tt-bridge --controller 10.231.1.2:502" ]'
check "the rig host names its backend" 'grep -q "rig backend bridge" "$work/rig.err"'
out="$(dry ctl)"; rc=$?
check "the control host's deployment (no rig section) is accepted" '[ $rc -eq 0 ]'
check "the control host runs IK and planner" '[ "$out" = "$(printf "ik: tt-ik --mode dynamic\nplanner: tt-planner")" ]'
check "the control host claims no rig" 'grep -q "no rig on this host" "$work/ctl.err"'
out="$(dry ops)"; rc=$?
check "the operator host's deployment is accepted" '[ $rc -eq 0 ] && [ "$out" = "record: tt-record --out rig-lab.mcap" ]'
check "the recorder is a super-client" 'jq -e ".processes[0].env.TT_DDS_PROFILE == \"tt_multihost_super\"" "$work/out/ops/deployment.json" >/dev/null'
check "a host with servers only gets no deployment" '[ ! -e "$work/out/ds2/deployment.json" ]'
check "... but its discovery-server script" '[ -x "$work/out/ds2/discovery-backup.sh" ] && grep -q "tt_ds_backup@" "$work/out/ds2/discovery-backup.sh"'
check "every host's profile whitelists its own address only" \
  'grep -q "<address>10.231.0.20</address>" "$work/out/ctl/profile.xml" && ! grep -q "<address>10.231.0.10</address>" "$work/out/ctl/profile.xml"'
check "dds.env names the host's own profile" 'grep -qx "TT_DDS_PROFILE_FILE=$work/out/ops/profile.xml" "$work/out/ops/dds.env"'
"$launch" --render "$work/one" --host ctl "$work/hosts.json" >/dev/null 2>&1
check "--render --host renders that host only" '[ -d "$work/one/ctl" ] && [ "$(ls "$work/one")" = ctl ]'

# Two servers on one host and port: the second could not bind (Fast DDS takes the port on every whitelisted
# address of the host), so the file is refused with the field named.
jq '.discovery_servers[1].address = "10.231.0.41" | .discovery_servers[1].port = 11811
    | .hosts[3].addresses = ["10.231.0.40", "10.231.0.41"] | .discovery_servers[0].host = "ds2"
    | .discovery_servers[0].address = "10.231.0.40"' "$work/hosts.json" > "$work/same-port.json"
"$launch" --render "$work/out2" "$work/same-port.json" >/dev/null 2>"$work/same-port.err"; rc=$?
check "two servers on one host and port are refused" '[ $rc -eq 2 ] && grep -q "discovery_servers\[1\].port: 11811 is also" "$work/same-port.err"'
"$launch" --dry-run --host ds2 "$work/same-port.json" >/dev/null 2>"$work/same-port-host.err"; rc=$?
check "... by --host too" '[ $rc -eq 2 ] && grep -q "discovery_servers\[1\].port" "$work/same-port-host.err"'
jq '.discovery_servers[1].port = 11812' "$work/same-port.json" > "$work/two-ports.json"
"$launch" --render "$work/out3" "$work/two-ports.json" >/dev/null 2>&1
check "... on two ports they are accepted" '[ $? -eq 0 ] && grep -q "<port>11812</port>" "$work/out3/ctl/profile.xml"'

# --host: which host is given, never guessed.
out="$("$launch" "$work/hosts.json" 2>&1)"; rc=$?
check "an installation without --host is refused, listing the hosts" '[ $rc -eq 2 ] && grep -q "hosts: rig, ctl, ops, ds2" <<<"$out"'
out="$("$launch" --host lab "$work/hosts.json" 2>&1)"; rc=$?
check "an unknown host is refused, listing the hosts" '[ $rc -eq 2 ] && grep -q "no host named \"lab\" (hosts: rig, ctl, ops, ds2)" <<<"$out"'
out="$("$launch" --host rig "$src/deploy/deployments/twin.json" 2>&1)"; rc=$?
check "--host with a deployment file is refused" '[ $rc -eq 2 ] && grep -q "needs an installation file" <<<"$out"'

# --dry-run for one host: its server first, then its processes, and the rendered profile (kept to look at).
out="$("$launch" --dry-run --host ctl "$work/hosts.json" 2>"$work/host-ctl.err")"; rc=$?
profile="$(sed -n 's/^profile file: //p' <<<"$out")"
check "--dry-run --host ctl is accepted" '[ $rc -eq 0 ]'
check "... prints the rendered profile, in the runtime folder" '[ -f "$profile" ] && [[ "$profile" == "$XDG_RUNTIME_DIR"/tt-launch-rig-lab-ctl-*/profile.xml ]]'
check "... which whitelists the host's address" 'grep -q "<address>10.231.0.20</address>" "$profile"'
check "... and warns that this machine is not that host (10.231.0.20 is nowhere here)" \
  'grep -q "host .ctl.: not an address of this machine: 10.231.0.20 (wrong --host?)" "$work/host-ctl.err"'
check "... then the processes, IK and planner (the backup server moved to ds2)" \
  '[ "$(sed 1d <<<"$out")" = "$(printf "ik: tt-ik --mode dynamic\nplanner: tt-planner")" ]'
out="$("$launch" --dry-run --host ds2 "$work/hosts.json" 2>/dev/null)"; rc=$?
profile="$(sed -n 's/^profile file: //p' <<<"$out")"
check "a host with a server only runs the server" \
  '[ $rc -eq 0 ] && [ "$(sed 1d <<<"$out")" = "discovery-backup: fast-discovery-server -x tt_ds_backup@$profile" ]'
out="$("$launch" --dry-run --host ops "$src/deploy/multihost/hosts.json" 2>/dev/null)"; rc=$?
profile="$(sed -n 's/^profile file: //p' <<<"$out")"
check "the shipped operator host runs its server before the recorder" \
  '[ $rc -eq 0 ] && [ "$(sed 1d <<<"$out")" = "$(printf "discovery-primary: fast-discovery-server -x tt_ds_primary@%s\nrecord: tt-record --out rig-lab.mcap" "$profile")" ]'

# A real run of one host, no DDS needed: a stand-in fast-discovery-server (found first in --bin-dir) and shell
# processes. Host "h" carries both servers, a client started 0.5 s after the first, and a task that ends it.
mkdir -p "$work/bin"
cat > "$work/bin/fast-discovery-server" <<'SH'
#!/bin/sh
# Stand-in: says which profile it serves, and stays up until stopped (or dies when its profile says "die").
echo "serving $2 profile_file=$(test -f "${2#*@}" && echo present) env=$TT_DDS_PROFILE_FILE"
case "$2" in tt_ds_primary@*) [ -e "$STANDIN_KILL_PRIMARY" ] && { sleep 0.3; exit 9; } ;; esac
trap 'exit 0' TERM
while true; do sleep 0.05; done
SH
chmod +x "$work/bin/fast-discovery-server"
cat > "$work/run.json" <<JSON
{"name": "t", "profile_file": "$src/deploy/profiles/multihost.xml", "domain_id": 151, "time_base": "sim",
 "discovery_servers": [{"host": "h", "address": "127.0.0.1", "port": 11811},
                       {"host": "h", "address": "127.0.0.1", "port": 11812}],
 "hosts": [{"name": "h", "addresses": ["127.0.0.1"], "processes": [
   {"name": "rig", "executable": "sh", "rig": true,
    "args": ["-c", "echo start \$(date +%s.%N) backend=\$TT_RIG_BACKEND domain=\$TT_DOMAIN_ID; trap 'exit 0' TERM; while true; do sleep 0.05; done"]},
   {"name": "late", "executable": "sh", "start_delay_s": 0.5, "task": true,
    "args": ["-c", "echo start \$(date +%s.%N) profile=\$TT_DDS_PROFILE; sleep 1.5; test -f \$TT_DDS_PROFILE_FILE && echo still-there"]}]}]}
JSON
out="$(timeout 30 "$launch" --bin-dir "$work/bin" --host h "$work/run.json" 2>&1)"; rc=$?
order="$(grep -o "started [a-z-]*" <<<"$out" | cut -d' ' -f2 | tr '\n' ' ')"
check "a host run ends with its task's status" '[ $rc -eq 0 ]'
check "... servers first, then the rig, then the others" '[ "$order" = "discovery-primary discovery-backup rig late " ]'
check "... the servers get the rendered profile, which exists while they run" \
  'grep -q "^\[discovery-backup\] serving tt_ds_backup@$XDG_RUNTIME_DIR/tt-launch-t-h-.*/profile.xml profile_file=present env=$XDG_RUNTIME_DIR/" <<<"$out"'
check "... the clients get the host's environment" \
  'grep -q "^\[rig\] start .* backend=twin domain=151$" <<<"$out" && grep -q "^\[late\] start .* profile=tt_multihost$" <<<"$out"'
t_rig="$(sed -n 's/^\[rig\] start \([0-9.]*\).*/\1/p' <<<"$out")"; t_late="$(sed -n 's/^\[late\] start \([0-9.]*\).*/\1/p' <<<"$out")"
check "... start_delay_s: the late client starts 0.5 s after the rig" \
  'awk -v a="$t_rig" -v b="$t_late" "BEGIN{exit !(b - a >= 0.45 && b - a < 5)}"'
check "... its runtime folder is removed on exit" '[ -z "$(ls -d "$XDG_RUNTIME_DIR"/tt-launch-t-h-* 2>/dev/null)" ]'
# One of the two servers dies: reported, and the others keep running until the task ends.
touch "$work/kill-primary"
out="$(STANDIN_KILL_PRIMARY="$work/kill-primary" timeout 30 "$launch" --bin-dir "$work/bin" --host h "$work/run.json" 2>&1)"; rc=$?
check "a dead server of two is reported, the others keep running" \
  'grep -q "discovery-primary (pid [0-9]*) died with exit status 9; the others keep running" <<<"$out" && grep -q "^\[late\] still-there$" <<<"$out"'
check "... and the launcher's status says something died" '[ $rc -ne 0 ]'
check "... its runtime folder is removed then too" '[ -z "$(ls -d "$XDG_RUNTIME_DIR"/tt-launch-t-h-* 2>/dev/null)" ]'

echo "$failures failure(s)"
[ $failures -eq 0 ]
