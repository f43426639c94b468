#!/usr/bin/env bash
# Issue 7 items 3-4: the `secure` profile. One case per ctest test:
#   keystore         make-keystore.sh: signatures verify, keys 0600, a second run keeps every key, the matrix
#                    gives tt/ik/command to tt-ik alone and tt/rig/state to the rig alone, bad arguments exit 2
#   builtin          the security plugins are in this Fast DDS: a bogus certificate path stops the participant
#   loop             tt-launch runs the eq. 31 goal (2 periods, sim time) end to end with the secure profile
#   unauthenticated  a participant without a certificate (the local profile) writes commands: the rig applies 0
#   foreign_ca       one with a certificate and permissions of another CA (same names, full grants): 0
#   unpermitted      one with a valid certificate whose permissions do not grant tt/ik/command: 0
#   wire             tcpdump on lo during a secure and a local eq. 31 run: no topic, type, goal id or writer id
#                    in clear text with the secure profile, all of them with the local one
#   heal             tt::dds's starved-reader healing (the cure of the start-up key-exchange fault): a matched
#                    tt/rig/state reader that gets nothing is recreated after 2 s with the secure profile, the
#                    replacement receives, a fed reader is left alone; never with the local profile or when off
# The attack cases count what the rig applied from its own report (RigState.last_command_seq, read by an
# authorised watcher) in the attacker's seq range, and end with a positive control on the same rig: tt-ik's
# certificate gets its commands applied (so a zero is not a broken counter).
# Each case makes its keystore in a temporary folder and runs in a network namespace of its own with only
# loopback (so the capture sees only this test's traffic). Without root or namespaces the case fails, naming
# what is missing; TT_ALLOW_SKIP=1 makes that a skip (77). The script ends itself after TT_SECURITY_TIMEOUT_S
# (default 220 s, below ctest's 240) and removes its processes and every private key on every exit; the logs
# of a failed case are kept.
# usage: security_test.sh CASE BIN_DIR SOURCE_DIR DOMAIN_ID        exit 0 pass, 1 fail, 77 skipped
# TT_SECURITY_METADATA=ENCRYPT|SIGN|NONE runs a case with another governance metadata protection.
set -uo pipefail
case_name="${1:?usage: security_test.sh CASE BIN_DIR SOURCE_DIR DOMAIN_ID}"
bin="${2:?usage: security_test.sh CASE BIN_DIR SOURCE_DIR DOMAIN_ID}"
src="${3:?usage: security_test.sh CASE BIN_DIR SOURCE_DIR DOMAIN_ID}"
domain="${4:?usage: security_test.sh CASE BIN_DIR SOURCE_DIR DOMAIN_ID}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tt_test_name="security[$case_name]"
# shellcheck source=../support/test_script.sh
. "$here/../support/test_script.sh"
tt_self_timeout "${TT_SECURITY_TIMEOUT_S:-$([ "$case_name" = keystore ] && echo 100 || echo 220)}" "$@"

log() { printf 'security[%s]: %s\n' "$case_name" "$*" >&2; }
fail() { log "FAIL: $*"; exit 1; }

command -v openssl >/dev/null || fail "openssl missing (deploy/setup.sh installs it)"
command -v jq >/dev/null || fail "jq missing (deploy/setup.sh installs it)"

if [ "$case_name" != keystore ] && [ "${TT_SECURITY_NETNS:-}" != "$$-inside" ]; then
  [ "$(id -u)" -eq 0 ] || tt_missing "root, for a private network namespace (unshare --net)"
  unshare --net true 2>/dev/null || tt_missing "permission for unshare --net"
  # Re-run this script inside a namespace of its own; the marker carries the child's pid-to-be via exec.
  exec unshare --net bash -c 'ip link set lo up && export TT_SECURITY_NETNS="$$-inside" && exec "$0" "$@"' \
    "$0" "$@"
fi

work="$(mktemp -d /tmp/tt-security.XXXXXX)"
pids=()
status_on_exit=1
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill -TERM -- "-$pid" 2>/dev/null; done
  sleep 0.3
  for pid in "${pids[@]}"; do kill -KILL -- "-$pid" 2>/dev/null; done
  # The logs of a failed run are kept, never its private keys (test-only, made for this run).
  if [ "$status_on_exit" -eq 0 ]; then
    rm -rf "$work"
  else
    find "$work" \( -name 'key.pem' -o -name '*.key' \) -delete 2>/dev/null
    log "logs kept in $work (private keys removed)"
  fi
}
trap cleanup EXIT
trap 'log "FAIL: stopped by a signal (own time limit: ${TT_SELF_TIMEOUT:-none} s)"; exit 1' INT TERM
pass() { status_on_exit=0; log "PASS"; exit 0; }

keystore() {  # keystore DIR [make-keystore options]: the keystore of the processes these tests run
  local dir="$1"; shift
  "$src/deploy/security/make-keystore.sh" "$dir" --processes twin,ik,planner,mission,ttctl,record \
    --domains "$domain-$domain" ${TT_SECURITY_METADATA:+--metadata-protection "$TT_SECURITY_METADATA"} "$@" >"$dir.log" 2>&1 || { cat "$dir.log" >&2; fail "make-keystore.sh $dir failed"; }
}
start() {  # start NAME CMD...: in its own process group, output to $work/NAME.log
  local name="$1"; shift
  setsid "$@" >"$work/$name.log" 2>&1 &
  pids+=("$!")
}
json_field() { jq -r "$2" <<<"$1"; }

# ----------------------------------------------------------------------------------------------------------
case_keystore() {
  local ks="$work/ks"
  keystore "$ks"
  local n sum_before sum_after
  for n in twin ik planner mission ttctl record; do
    [ "$(stat -c %a "$ks/$n/key.pem")" = 600 ] || fail "$n/key.pem is not mode 0600"
    openssl verify -CAfile "$ks/ca/identity_ca.pem" "$ks/$n/cert.pem" >/dev/null 2>&1 ||
      fail "$n/cert.pem does not verify against the identity CA"
    openssl smime -verify -text -in "$ks/$n/permissions.p7s" -CAfile "$ks/ca/permissions_ca.pem" -out "$work/$n.perm" \
      >/dev/null 2>&1 || fail "$n/permissions.p7s is not signed by the permissions CA"
    # The signed content is the permissions document (text/plain as -text writes it).
    cmp -s <(tr -d '\r' <"$work/$n.perm") "$ks/$n/permissions.xml" || fail "$n/permissions.p7s does not carry permissions.xml"
    # The grant's subject is the certificate's subject.
    grep -q "<subject_name>$(openssl x509 -in "$ks/$n/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')</subject_name>" \
      "$ks/$n/permissions.xml" || fail "$n's grant does not name its certificate's subject"
  done
  for n in identity_ca permissions_ca; do
    [ "$(stat -c %a "$ks/ca/$n.key")" = 600 ] || fail "ca/$n.key is not mode 0600"
  done
  openssl smime -verify -in "$ks/governance.p7s" -CAfile "$ks/ca/permissions_ca.pem" -out "$work/gov.xml" >/dev/null 2>&1 ||
    fail "governance.p7s is not signed by the permissions CA"
  # The identity CA must not be able to sign permissions: two CAs.
  openssl smime -verify -in "$ks/governance.p7s" -CAfile "$ks/ca/identity_ca.pem" -out /dev/null >/dev/null 2>&1 &&
    fail "governance.p7s verifies against the identity CA: the two CAs are the same"
  grep -q '<allow_unauthenticated_participants>false' "$ks/governance.xml" || fail "governance allows unauthenticated participants"
  for k in discovery liveliness rtps; do
    grep -q "<${k}_protection_kind>ENCRYPT<" "$ks/governance.xml" || fail "governance: $k protection is not ENCRYPT"
  done
  grep -q '<data_protection_kind>ENCRYPT<' "$ks/governance.xml" && ! grep -q '<data_protection_kind>[^E]' "$ks/governance.xml" ||
    fail "governance: topic data is not encrypted for every rule"
  # The matrix: exactly one publisher of tt/ik/command (ik), of tt/rig/state only the rig.
  local writers
  writers="$(grep -l '<topic>tt/ik/command</topic>' "$ks"/*/permissions.xml | while read -r f; do
               sed -n '/<publish>/,/<\/publish>/p' "$f" | grep -q 'tt/ik/command' && basename "$(dirname "$f")"; done | sort | tr '\n' ' ')"
  [ "$writers" = "ik " ] || fail "publishers of tt/ik/command: '$writers', expected 'ik'"
  writers="$(for f in "$ks"/*/permissions.xml; do
               sed -n '/<publish>/,/<\/publish>/p' "$f" | grep -q 'tt/rig/state' && basename "$(dirname "$f")"; done | sort | tr '\n' ' ')"
  [ "$writers" = "twin " ] || fail "publishers of tt/rig/state: '$writers', expected 'twin'"
  # secure.xml: a participant profile per process with absolute file:// paths, and every topic's QoS.
  python3 - "$ks/secure.xml" "$src/deploy/profiles/local.xml" <<'EOF' || fail "secure.xml is not what it should be"
import sys, xml.etree.ElementTree as ET
ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
secure, local = ET.parse(sys.argv[1]).getroot(), ET.parse(sys.argv[2]).getroot()
names = {p.get("profile_name") for p in secure.iterfind(".//f:participant", ns)}
want = {f"tt_secure_{n}" for n in "twin ik planner mission ttctl record".split()}
assert names == want, f"participant profiles {sorted(names)}"
for p in secure.iterfind(".//f:property", ns):
    v = p.find("f:value", ns).text
    if v.startswith("file:"):
        import os
        assert v.startswith("file:///") and os.path.isfile(v[7:]), f"not an absolute existing file: {v}"
for kind in ("data_writer", "data_reader"):
    a = sorted(ET.tostring(e) for e in local.iterfind(f".//f:{kind}", ns))
    b = sorted(ET.tostring(e) for e in secure.iterfind(f".//f:{kind}", ns))
    assert a == b and len(a) == 11, f"{kind} profiles differ from local.xml ({len(a)} vs {len(b)})"
EOF
  # Idempotent: a second run keeps every key and certificate and still verifies.
  sum_before="$(cat "$ks"/ca/*.key "$ks"/*/key.pem "$ks"/*/cert.pem | sha256sum)"
  keystore "$ks"
  sum_after="$(cat "$ks"/ca/*.key "$ks"/*/key.pem "$ks"/*/cert.pem | sha256sum)"
  [ "$sum_before" = "$sum_after" ] || fail "a second run changed keys or certificates"
  openssl smime -verify -in "$ks/ik/permissions.p7s" -CAfile "$ks/ca/permissions_ca.pem" -out /dev/null >/dev/null 2>&1 ||
    fail "after a second run, ik/permissions.p7s does not verify"
  # Bad input: a clear error and exit 2, nothing half-made.
  local rc
  "$src/deploy/security/make-keystore.sh" "$work/bad" --processes ik,nosuch >"$work/bad.log" 2>&1; rc=$?
  [ "$rc" -eq 2 ] && grep -q "unknown process 'nosuch'" "$work/bad.log" || fail "an unknown process: exit $rc, $(cat "$work/bad.log")"
  "$src/deploy/security/make-keystore.sh" >"$work/bad.log" 2>&1; rc=$?
  [ "$rc" -eq 2 ] || fail "no OUTDIR: exit $rc"
  "$src/deploy/security/make-keystore.sh" "$work/bad" --domains 5-300 >"$work/bad.log" 2>&1; rc=$?
  [ "$rc" -eq 2 ] || fail "--domains 5-300: exit $rc"
  pass
}

# ----------------------------------------------------------------------------------------------------------
case_builtin() {
  local ks="$work/ks" out rc
  keystore "$ks"
  out="$("$bin/tt_security_probe" write --seconds 0.5 --seq-base 1 --writer-id builtin-check \
          --profile-file "$ks/secure.xml" --profile tt_secure_ik --domain "$domain" 2>"$work/good.log")" ||
    fail "probe with a valid certificate: exit $?"
  [ "$(json_field "$out" .participant)" = true ] || fail "a participant with a valid certificate was refused: $out $(cat "$work/good.log")"
  # The same profile with a certificate path that does not exist: Fast DDS must refuse the participant, which
  # it does only when the security plugins are built in (without them the properties are ignored).
  sed "s|file://$ks/ik/cert.pem|file://$work/no-such-cert.pem|" "$ks/secure.xml" >"$work/bogus.xml"
  grep -q "no-such-cert.pem" "$work/bogus.xml" || fail "could not make the bogus profile"
  out="$("$bin/tt_security_probe" write --seconds 0.5 --seq-base 1 --writer-id builtin-check \
          --profile-file "$work/bogus.xml" --profile tt_secure_ik --domain "$domain" 2>"$work/bogus.log")"; rc=$?
  [ "$rc" -eq 0 ] || fail "probe with a bogus certificate crashed (exit $rc): $(cat "$work/bogus.log")"
  [ "$(json_field "$out" .participant)" = false ] || fail "a participant with a bogus certificate path was created: $out"
  # The security plugin itself (Fast DDS's SECURITY log category) names the missing file.
  grep -q '\[SECURITY\].*no-such-cert.pem' "$work/bogus.log" ||
    fail "the refusal does not come from the security plugin: $(cat "$work/bogus.log")"
  log "refusal: $(grep '\[SECURITY\]' "$work/bogus.log" | head -1)"
  pass
}

# ----------------------------------------------------------------------------------------------------------
# deployment PROFILE_FILE SECURE(true/false) OUT: the committed main-job-secure.json, this domain, 2 periods of eq. 31 (scored over the second)
deployment() {
  local profile_file="$1" secure="$2" out="$3"
  jq --arg pf "$profile_file" --argjson domain "$domain" --arg mech "$src/deploy/mechanism/paper_rig.json" \
     --arg summary "$work/summary-$secure.json" --argjson secure "$secure" '
      .profile_file = $pf | .domain_id = $domain | .mechanism = $mech
      | (.processes[] | select(.name == "mission") | .args) = ["--goals", "eq31", "--periods", "2", "--out", $summary]
      | if $secure then . else (.profile = "tt_local" | del(.rig.processes[].env) | del(.processes[].env)) end' \
     "$src/deploy/deployments/main-job-secure.json" >"$out" || fail "could not write $out"
}
run_loop() {  # run_loop DEPLOYMENT LOG: tt-launch to the end of the mission; its exit status
  # One run takes 8-11 s here (5 runs of the loop case, load average 7). A failed run is run once more only when
  # the kernel dropped UDP datagrams meanwhile (the stalls of deploy/security/README.md, "Start-up key exchange
  # and stalls", come with such drops); any other failure, or a second one, fails the test.
  local udp_before cause
  udp_before="$(tt_udp_receive_errors)"
  timeout 45 "$bin/tt-launch" "$1" >"$2" 2>&1 && return 0
  cause="$(tt_retry_cause "$udp_before")"
  [ -n "$cause" ] || return 1
  log "RETRY: $cause; the failed run: $(grep -E 'error|critical' "$2" | head -1)"
  mv "$2" "$2.failed"
  timeout 45 "$bin/tt-launch" "$1" >"$2" 2>&1
}
check_summary() {  # check_summary FILE
  [ -f "$1" ] || fail "no summary $1"
  local n samples err
  n="$(jq '.trajectories | length' "$1")"
  samples="$(jq '.trajectories[0].samples // 0' "$1")"
  err="$(jq '.trajectories[0].max_error_m // 1' "$1")"
  # One period scored at 500 Hz: 500 samples (measured 500 in 5 of 5 runs); tt-mission itself fails under 450.
  [ "$n" -eq 1 ] && [ "$samples" -ge 450 ] || fail "$1: expected one scored trajectory, got $n with $samples samples"
  # The profile must not change the control, only its transport: measured 7.74 um in 5 of 5 runs (sim time, so
  # the same figure each run; the local profile's eq. 31 in e2e: 8.2 um), bound 20 um.
  awk -v e="$err" 'BEGIN { exit !(e < 2e-5) }' || fail "$1: max tracking error $err m >= 20 um"
  log "eq31: $samples samples, max error $err m, latency p50 $(jq '.latency_us.p50' "$1") us"
}

case_loop() {
  local ks="$work/ks" rc
  keystore "$ks"
  deployment "$ks/secure.xml" true "$work/secure.json"
  run_loop "$work/secure.json" "$work/launch.log"; rc=$?
  [ "$rc" -eq 0 ] || { tail -40 "$work/launch.log" >&2; fail "tt-launch with the secure profile: exit $rc"; }
  check_summary "$work/summary-true.json"
  # Every process really ran secured: each created its participant from its own tt_secure_ profile.
  grep -q 'tt_secure' "$work/secure.json" || fail "the deployment does not use the secure profiles"
  pass
}

# ----------------------------------------------------------------------------------------------------------
hold_length() {  # the twin's start lengths (centroid 0,0,0.5 at rest): commands of these lengths move nothing
  echo '{"op":"ik","r":[0,0,0.5]}' | "$bin/ttctl" kinematics | jq -r '.l | map(tostring) | join(",")'
}
start_twin() {  # start_twin PROFILE_FILE PROFILE LOGNAME: the rig, enabled, in wall time
  start "$3" "$bin/tt-twin" --profile-file "$1" --profile "$2" --domain "$domain" --time-base wall --enabled \
    --rate 200 --mechanism "$src/deploy/mechanism/paper_rig.json"
  # The rig first, as tt-launch does: participants that start within the same few milliseconds sometimes never
  # complete the PKI-DH handshake with Fast DDS 2.9 (seen: a watcher that got no state in 11 s).
  local i
  for i in $(seq 100); do grep -q 'running' "$work/$3.log" 2>/dev/null && break; sleep 0.1; done
  grep -q 'running' "$work/$3.log" || fail "the twin did not start: $(tail -5 "$work/$3.log")"
  sleep 1
}
# attack WATCH_FILE WATCH_PROFILE WRITE_FILE WRITE_PROFILE SEQ_BASE SECONDS TAG: writes commands while an
# authorised watcher counts what the rig applied; sets write_json and watch_json.
write_json="" watch_json="" intruder_json=""
attack() {
  local watch_file="$1" watch_profile="$2" write_file="$3" write_profile="$4" base="$5" seconds="$6" tag="$7"
  "$bin/tt_security_probe" watch --seconds "$((seconds + 3))" --seq-base "$base" --seq-span 1000000 \
    --profile-file "$watch_file" --profile "$watch_profile" --domain "$domain" >"$work/watch-$tag.json" 2>"$work/watch-$tag.log" &
  local watcher=$!
  sleep 1
  write_json="$("$bin/tt_security_probe" write --seconds "$seconds" --seq-base "$base" --writer-id "intruder-$tag" \
                 --length "$length" --profile-file "$write_file" --profile "$write_profile" --domain "$domain" \
                 2>"$work/write-$tag.log")" || fail "writer $tag: exit $? ($(tail -3 "$work/write-$tag.log"))"
  wait "$watcher" || fail "watcher $tag: exit $? ($(tail -3 "$work/watch-$tag.log"))"
  watch_json="$(cat "$work/watch-$tag.json")"
  log "$tag: writer $write_json"
  log "$tag: rig   $watch_json"
}
expect_none_applied() {  # expect_none_applied TAG
  [ "$(json_field "$watch_json" .states)" -gt 100 ] || fail "$1: the watcher saw too few rig states (is the rig up?): $watch_json"
  [ "$(json_field "$watch_json" .applied_in_range)" -eq 0 ] || fail "$1: the rig applied commands of the intruder: $watch_json"
  [ "$(json_field "$write_json" .max_matched_readers)" -eq 0 ] || fail "$1: the intruder's writer matched a reader: $write_json"
}
expect_applied() {  # expect_applied TAG: the positive control
  [ "$(json_field "$write_json" .written)" -gt 100 ] || fail "$1: the control wrote too few commands: $write_json"
  [ "$(json_field "$watch_json" .applied_in_range)" -gt 20 ] || fail "$1: the rig applied too few commands of an authorised writer: $watch_json"
}
# The common attack scenario: a secure rig, the intruder, then tt-ik's certificate as the positive control.
secure_rig_attack() {  # secure_rig_attack KS WRITE_FILE WRITE_PROFILE TAG
  start_twin "$1/secure.xml" tt_secure_twin twin
  attack "$1/secure.xml" tt_secure_record "$2" "$3" 1000000 8 "$4"
  expect_none_applied "$4"
  intruder_json="$write_json"
  attack "$1/secure.xml" tt_secure_record "$1/secure.xml" tt_secure_ik 2000000 6 control
  expect_applied control
}

case_unauthenticated() {
  local ks="$work/ks" local_xml="$src/deploy/profiles/local.xml"
  keystore "$ks"
  length="$(hold_length)" || fail "ttctl kinematics gave no hold lengths"
  secure_rig_attack "$ks" "$local_xml" tt_local unauthenticated
  # It really tried: its participant and writer were made and it wrote for 8 s (to nobody).
  [ "$(json_field "$intruder_json" .written)" -gt 100 ] || fail "the intruder did not write: $intruder_json"
  # Confidentiality at the DDS level too: an unauthenticated reader sees none of the secure rig's states.
  "$bin/tt_security_probe" watch --seconds 3 --seq-base 0 --seq-span 1 --profile-file "$local_xml" --profile tt_local \
    --domain "$domain" >"$work/local-watch.json" 2>"$work/local-watch.log" || fail "local watcher: exit $?"
  [ "$(jq .states "$work/local-watch.json")" -eq 0 ] || fail "an unauthenticated reader got rig states: $(cat "$work/local-watch.json")"
  # And the same intruder does command a rig that runs the local profile: the zero above is the profile's doing.
  for pid in "${pids[@]}"; do kill -TERM -- "-$pid" 2>/dev/null; done
  sleep 1
  start_twin "$local_xml" tt_local twin-local
  attack "$local_xml" tt_local "$local_xml" tt_local 3000000 6 local-control
  expect_applied local-control
  pass
}

case_foreign_ca() {
  local ks="$work/ks" foreign="$work/foreign"
  keystore "$ks"
  # Same process names and subjects, a complete grant, all from a CA pair the rig does not trust.
  keystore "$foreign" --ca-subject-prefix tensegrity-twin
  cmp -s "$ks/ca/identity_ca.pem" "$foreign/ca/identity_ca.pem" && fail "the foreign CA is the same CA"
  length="$(hold_length)" || fail "ttctl kinematics gave no hold lengths"
  secure_rig_attack "$ks" "$foreign/secure.xml" tt_secure_ik foreign-ca
  # It really tried: its own CA accepted its certificate, so it had a participant and a writer, and wrote.
  [ "$(json_field "$intruder_json" .written)" -gt 100 ] || fail "the intruder did not write: $intruder_json"
  pass
}

case_unpermitted() {
  local ks="$work/ks"
  keystore "$ks"
  length="$(hold_length)" || fail "ttctl kinematics gave no hold lengths"
  # tt-mission's certificate is valid and from the right CA; its grant lets it write goals and rig control,
  # not commands.
  secure_rig_attack "$ks" "$ks/secure.xml" tt_secure_mission unpermitted
  # Authentication let it in (its participant exists): the zero is the permissions' doing.
  [ "$(json_field "$intruder_json" .participant)" = true ] || fail "tt-mission's participant was refused: $intruder_json"
  pass
}

# ----------------------------------------------------------------------------------------------------------
capture() {  # capture PCAP: tcpdump on lo in this namespace until stop_capture
  tcpdump -i lo -U -s 0 -w "$1" udp >"$work/tcpdump.log" 2>&1 &
  capture_pid=$!
  local i
  for i in $(seq 50); do grep -q 'listening on' "$work/tcpdump.log" && return 0; sleep 0.1; done
  fail "tcpdump did not start: $(cat "$work/tcpdump.log")"
}
stop_capture() { kill -INT "$capture_pid"; wait "$capture_pid" 2>/dev/null; }

case_wire() {
  command -v tcpdump >/dev/null || fail "tcpdump missing (deploy/setup.sh installs it)"
  local ks="$work/ks" rc needles=() n result
  keystore "$ks"
  # Topic names, type names, the goal id tt-mission sends and a writer id (the header of tt-ik's commands).
  local topics=(tt/ik/command tt/rig/state tt/plan/setpoint tt/plan/goal) types=(tt::ActuatorCommand tt::RigState tt::Goal)
  local values=(mission-eq31-1) ids=(tt-ik)
  for n in "${topics[@]}" "${types[@]}" "${values[@]}" "${ids[@]}"; do needles+=(--needle "$n"); done

  deployment "$ks/secure.xml" true "$work/secure.json"
  capture "$work/secure.pcap"
  run_loop "$work/secure.json" "$work/launch-secure.log"; rc=$?
  stop_capture
  [ "$rc" -eq 0 ] || { tail -30 "$work/launch-secure.log" >&2; fail "secure run: exit $rc"; }
  result="$(python3 "$here/wire_check.py" "$work/secure.pcap" "${needles[@]}")" || fail "wire_check on the secure capture"
  log "secure: $result"
  [ "$(jq .datagrams.srtps <<<"$result")" -gt 1000 ] || fail "secure: too few protected (SRTPS) datagrams: $result"
  # Outside SPDP and the handshake, every submessage is protected (before the participant key is there, each
  # submessage on its own: SEC_PREFIX/BODY/POSTFIX).
  [ "$(jq .plain_submessages <<<"$result")" -eq 0 ] || fail "secure: RTPS submessages in the clear: $result"
  for n in "${topics[@]}" "${ids[@]}"; do
    # Allowed only where DDS Security sends in the clear by design: the participant announcement (name) and
    # the handshake (the certificate's subject, the signed permissions document with its topic names).
    [ "$(jq --arg n "$n" '.needles[$n].srtps + .needles[$n].other + .needles[$n].not_rtps' <<<"$result")" -eq 0 ] ||
      fail "secure: '$n' in clear text outside the handshake: $result"
  done
  for n in "${types[@]}" "${values[@]}"; do
    [ "$(jq --arg n "$n" '[.needles[$n][]] | add' <<<"$result")" -eq 0 ] || fail "secure: '$n' in clear text: $result"
  done

  # The same loop with the local profile: the same check must find every needle (so it can fail).
  deployment "$src/deploy/profiles/local.xml" false "$work/local.json"
  capture "$work/local.pcap"
  run_loop "$work/local.json" "$work/launch-local.log"; rc=$?
  stop_capture
  [ "$rc" -eq 0 ] || { tail -30 "$work/launch-local.log" >&2; fail "local run: exit $rc"; }
  result="$(python3 "$here/wire_check.py" "$work/local.pcap" "${needles[@]}")" || fail "wire_check on the local capture"
  log "local: $result"
  [ "$(jq .plain_submessages <<<"$result")" -gt 1000 ] || fail "local: too few clear RTPS submessages: $result"
  for n in "${topics[@]}" "${types[@]}" "${values[@]}" "${ids[@]}"; do
    [ "$(jq --arg n "$n" '.needles[$n].other' <<<"$result")" -gt 0 ] || fail "local: '$n' not found in clear text: $result"
  done
  pass
}

# ----------------------------------------------------------------------------------------------------------
case_heal() {
  local ks="$work/ks" out
  keystore "$ks"
  # A writer that stays silent looks, to its reader, exactly like the writer of the start-up fault (matched,
  # nothing arrives on a topic whose writers always publish), so the probe plays that fault on purpose.
  out="$("$bin/tt_security_probe" heal --writer-profile tt_secure_twin --silent 6 --profile-file "$ks/secure.xml" \
          --profile tt_secure_planner --domain "$domain" 2>"$work/heal-secure.log")" || fail "heal probe (secure): exit $?"
  log "secure: $out"
  [ "$(jq .matched_while_silent <<<"$out")" -eq 1 ] || fail "secure: the silent writer was not matched: $out"
  jq -e '.recreations_while_silent >= 1 and .recreations_while_silent <= 2' <<<"$out" >/dev/null ||
    fail "secure: a matched reader that got nothing for 6 s was not recreated once or twice: $out"
  # Not before the 2 s wait (measured from a point just after the reader was made), and not much later than
  # 2 s after the writer was discovered (authentication takes 0.1-2 s, more under load).
  jq -e '.first_recreation_s >= 1.9 and .first_recreation_s < 5.5' <<<"$out" >/dev/null ||
    fail "secure: first recreation not 2 s after creation and discovery: $out"
  grep -q "warning.*reader of 'tt/rig/state' starved.*recreating" "$work/heal-secure.log" ||
    fail "secure: the recreation was not logged at warning level"
  # The replacement is attached to the loop and receives (100 Hz for 2 s), and a reader that gets its data is
  # never recreated.
  jq -e '.taken_while_writing > 100 and .control_taken > 100 and .control_recreations == 0 and .recreations == .recreations_while_silent' \
    <<<"$out" >/dev/null || fail "secure: the recreated reader or the control reader misbehaved: $out"

  out="$(TT_DDS_HEAL_AFTER_S=0 "$bin/tt_security_probe" heal --writer-profile tt_secure_twin --silent 4 \
          --profile-file "$ks/secure.xml" --profile tt_secure_planner --domain "$domain" 2>"$work/heal-off.log")" ||
    fail "heal probe (off): exit $?"
  log "off: $out"
  jq -e '.recreations == 0 and .taken_while_writing > 100' <<<"$out" >/dev/null || fail "TT_DDS_HEAL_AFTER_S=0 did not turn healing off: $out"

  local local_xml="$src/deploy/profiles/local.xml"
  out="$("$bin/tt_security_probe" heal --writer-profile tt_local --silent 4 --profile-file "$local_xml" \
          --profile tt_local --domain "$domain" 2>"$work/heal-local.log")" || fail "heal probe (local): exit $?"
  log "local: $out"
  jq -e '.recreations == 0 and .taken_while_writing > 100 and .control_taken > 100' <<<"$out" >/dev/null ||
    fail "local: a reader was recreated without the secure profile, or got nothing: $out"
  pass
}

case "$case_name" in
  keystore|builtin|loop|unauthenticated|foreign_ca|unpermitted|wire|heal) "case_$case_name" ;;
  *) fail "unknown case '$case_name'" ;;
esac
