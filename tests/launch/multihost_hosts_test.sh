#!/usr/bin/env bash
# The hosts of a multi-host installation, as deploy/multihost/render.py writes them, are deployments tt-launch
# takes: the rig host's (with its rig section) and the control and operator hosts' (without one) each list
# exactly their own processes; a host that only carries discovery servers gets no deployment, just its scripts;
# two servers that could not both bind their port are refused.
# usage: multihost_hosts_test.sh TT_LAUNCH SOURCE_DIR
set -u
launch="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failures=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; failures=$((failures + 1)); fi; }

# The example installation as shipped, plus a fourth host that carries only the backup discovery server.
python3 - "$src/deploy/multihost/hosts.json" "$work/hosts.json" <<'PY'
import json, sys, pathlib
src = pathlib.Path(sys.argv[1])
spec = json.loads(src.read_text())
for key in ("profile_file", "mechanism"):
    spec[key] = str((src.parent / spec[key]).resolve())
spec["hosts"].append({"name": "ds2", "addresses": ["10.231.0.40"]})
spec["discovery_servers"][1].update(host="ds2", address="10.231.0.40")
pathlib.Path(sys.argv[2]).write_text(json.dumps(spec))
PY
python3 "$src/deploy/multihost/render.py" "$work/hosts.json" "$work/out" >/dev/null 2>"$work/render.err"
check "render.py renders the installation" '[ $? -eq 0 ]'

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

# Two servers on one host and port: the second could not bind (Fast DDS takes the port on every whitelisted
# address of the host), so render.py refuses the file and names the field.
jq '.discovery_servers[1].address = "10.231.0.41" | .discovery_servers[1].port = 11811
    | .hosts[3].addresses = ["10.231.0.40", "10.231.0.41"] | .discovery_servers[0].host = "ds2"
    | .discovery_servers[0].address = "10.231.0.40"' "$work/hosts.json" > "$work/same-port.json"
python3 "$src/deploy/multihost/render.py" "$work/same-port.json" "$work/out2" >/dev/null 2>"$work/same-port.err"; rc=$?
check "two servers on one host and port are refused" '[ $rc -eq 2 ] && grep -q "discovery_servers\[1\].port" "$work/same-port.err"'
jq '.discovery_servers[1].port = 11812' "$work/same-port.json" > "$work/two-ports.json"
python3 "$src/deploy/multihost/render.py" "$work/two-ports.json" "$work/out3" >/dev/null 2>&1
check "... on two ports they are accepted" '[ $? -eq 0 ] && grep -q "<port>11812</port>" "$work/out3/ctl/profile.xml"'

echo "$failures failure(s)"
[ $failures -eq 0 ]
