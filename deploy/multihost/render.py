#!/usr/bin/env python3
"""Render the per-host files of a multi-host installation from its hosts file.

usage: render.py HOSTS.json OUTDIR [--host NAME]

For every host H of HOSTS.json (or only --host NAME) it writes OUTDIR/H/:
  profile.xml      the multihost profile (hosts.json's profile_file) with H's addresses in the UDP whitelist and
                   in the clients' metatraffic locator, and the discovery servers' addresses, ports and GUID
                   prefixes in every server list
  deployment.json  the processes of H in tt-launch's format (paths relative to the file); with a `rig` section
                   on the rig's host only; none for a host without processes (a discovery-server host)
  dds.env          KEY=VALUE lines: the environment tt-launch gives its children, for tools run by hand
                   (`set -a; . dds.env; set +a`) and for systemd's tt-process@.service EnvironmentFile
  mechanism.json   a copy of the rig file, so the folder can be copied to H as it is
  discovery-NAME.sh one per discovery server H carries: runs `fastdds discovery` with its profile

Errors in the hosts file are reported with the field named and exit status 2.
"""
import json
import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

NS = "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"
Q = "{" + NS + "}"
# fastdds discovery's convention for server i: "DS" i "_EPROSIMA" (44.53.<i>.5f.45.50.52.4f.53.49.4d.41).
SERVER_PROFILES = ["tt_ds_primary", "tt_ds_backup"]


class HostsError(Exception):
    pass


def server_prefix(index):
    return "44.53.{:02x}.5f.45.50.52.4f.53.49.4d.41".format(index)


def need(obj, key, kind, where):
    if not isinstance(obj, dict) or key not in obj:
        raise HostsError(f"{where}{key}: missing")
    value = obj[key]
    if kind is str and (not isinstance(value, str) or not value):
        raise HostsError(f"{where}{key}: must be a non-empty string")
    if kind is int and (not isinstance(value, int) or isinstance(value, bool)):
        raise HostsError(f"{where}{key}: must be an integer")
    if kind is list and (not isinstance(value, list) or not value):
        raise HostsError(f"{where}{key}: must be a non-empty array")
    return value


def check_ipv4(text, where):
    parts = text.split(".")
    if len(parts) != 4 or not all(p.isdigit() and 0 <= int(p) <= 255 for p in parts):
        raise HostsError(f"{where}: '{text}' is not an IPv4 address")
    return text


def load(path):
    try:
        spec = json.loads(Path(path).read_text())
    except OSError as e:
        raise HostsError(f"cannot be read: {e}")
    except json.JSONDecodeError as e:
        raise HostsError(f"not valid JSON: {e}")
    need(spec, "profile_file", str, "")
    domain = need(spec, "domain_id", int, "")
    if not 0 <= domain <= 232:
        raise HostsError("domain_id: must be in 0..232")
    if spec.get("time_base", "wall") not in ("wall", "sim"):
        raise HostsError('time_base: must be "wall" or "sim"')
    if spec.get("rig_backend", "twin") not in ("twin", "bridge"):
        raise HostsError('rig_backend: must be "twin" or "bridge"')
    hosts = need(spec, "hosts", list, "")
    names = set()
    for i, h in enumerate(hosts):
        w = f"hosts[{i}]."
        name = need(h, "name", str, w)
        if name in names:
            raise HostsError(f"{w}name: \"{name}\" is used twice")
        names.add(name)
        for j, a in enumerate(need(h, "addresses", list, w)):
            check_ipv4(a if isinstance(a, str) else "", f"{w}addresses[{j}]")
        for j, p in enumerate(h.get("processes", [])):
            need(p, "name", str, f"{w}processes[{j}].")
    servers = need(spec, "discovery_servers", list, "")
    if len(servers) > len(SERVER_PROFILES):
        raise HostsError(f"discovery_servers: at most {len(SERVER_PROFILES)} (primary, backup)")
    by_name = {h["name"]: h for h in hosts}
    for i, s in enumerate(servers):
        w = f"discovery_servers[{i}]."
        host = need(s, "host", str, w)
        if host not in by_name:
            raise HostsError(f"{w}host: no host named \"{host}\"")
        address = check_ipv4(need(s, "address", str, w), f"{w}address")
        if address not in by_name[host]["addresses"]:
            raise HostsError(f"{w}address: {address} is not one of host \"{host}\"'s addresses")
        port = s.get("port", 11811)
        if not isinstance(port, int) or not 1 <= port <= 65535:
            raise HostsError(f"{w}port: must be in 1..65535")
        # Fast DDS binds a server's UDP port on every whitelisted address of its host, whatever address the
        # locator names: a second server on the same host and port fails to start ("wasn't able to allocate
        # the specified listening port"), even on another address of that host.
        for j in range(i):
            if servers[j]["host"] == host and servers[j].get("port", 11811) == port:
                raise HostsError(f"{w}port: {port} is also discovery_servers[{j}]'s on host \"{host}\"; two "
                                 "servers on one host need different ports")
    rig_hosts = [h["name"] for h in hosts for p in h.get("processes", []) if p.get("rig")]
    if len(set(rig_hosts)) != 1:
        raise HostsError("hosts: exactly one host must carry the rig's processes (\"rig\": true)")
    return spec


def locator(address, port):
    loc = ET.Element(Q + "locator")
    udp = ET.SubElement(loc, Q + "udpv4")
    ET.SubElement(udp, Q + "address").text = address
    if port is not None:
        ET.SubElement(udp, Q + "port").text = str(port)
    return loc


def remote_server(index, server):
    rs = ET.Element(Q + "RemoteServer", {"prefix": server_prefix(index)})
    lst = ET.SubElement(rs, Q + "metatrafficUnicastLocatorList")
    lst.append(locator(server["address"], server.get("port", 11811)))
    return rs


def replace_children(parent, children):
    for c in list(parent):
        if c.tag is not ET.Comment:
            parent.remove(c)
    for c in children:
        parent.append(c)


def render_profile(template, spec, host):
    tree = ET.parse(template, parser=ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    root = tree.getroot()
    servers = spec["discovery_servers"]
    for wl in root.iter(Q + "interfaceWhiteList"):
        replace_children(wl, [])
        for a in host["addresses"]:
            ET.SubElement(wl, Q + "address").text = a
    for part in root.iter(Q + "participant"):
        name = part.get("profile_name")
        builtin = part.find(f"{Q}rtps/{Q}builtin")
        if builtin is None:
            continue
        own = builtin.find(Q + "metatrafficUnicastLocatorList")
        dlist = builtin.find(f"{Q}discovery_config/{Q}discoveryServersList")
        if name in SERVER_PROFILES:
            index = SERVER_PROFILES.index(name)
            if index >= len(servers):
                continue
            part.find(f"{Q}rtps/{Q}prefix").text = server_prefix(index)
            me = servers[index]
            replace_children(own, [locator(me["address"], me.get("port", 11811))])
            others = [remote_server(i, s) for i, s in enumerate(servers) if i != index]
            replace_children(dlist, others)
        elif dlist is not None:
            replace_children(dlist, [remote_server(i, s) for i, s in enumerate(servers)])
            if own is not None:
                replace_children(own, [locator(host["addresses"][0], None)])
    ET.register_namespace("", NS)
    ET.indent(tree, space="  ")
    return ET.tostring(root, encoding="unicode", xml_declaration=False)


def render_host(spec, base, host, out):
    out.mkdir(parents=True, exist_ok=True)
    template = (base / spec["profile_file"]).resolve()
    (out / "profile.xml").write_text('<?xml version="1.0" encoding="UTF-8"?>\n<!-- Rendered by deploy/multihost/'
                                     f'render.py for host "{host["name"]}" from {template.name}; edit hosts.json '
                                     'and render again instead of editing this copy. -->\n'
                                     + render_profile(template, spec, host) + "\n")
    mechanism = None
    if "mechanism" in spec:
        shutil.copyfile(base / spec["mechanism"], out / "mechanism.json")
        mechanism = "mechanism.json"
    profile = spec.get("profile", "tt_multihost")
    def process(p):
        entry = {k: p[k] for k in ("name", "executable", "args", "task") if k in p}
        env = dict(p.get("env", {}))
        if "profile" in p:
            env["TT_DDS_PROFILE"] = p["profile"]
        if env:
            entry["env"] = env
        return entry
    procs = host.get("processes", [])
    deployment = {
        "name": f'{spec.get("name", "multihost")}-{host["name"]}',
        "description": f'The processes of host "{host["name"]}" ({", ".join(host["addresses"])}), rendered from hosts.json.',
        "profile_file": "profile.xml",
        "profile": profile,
        "domain_id": spec["domain_id"],
        "time_base": spec.get("time_base", "wall"),
    }
    if mechanism:
        deployment["mechanism"] = mechanism
    rig = [process(p) for p in procs if p.get("rig")]
    if rig:
        deployment["rig"] = {"backend": spec.get("rig_backend", "twin"), "processes": rig}
    deployment["processes"] = [process(p) for p in procs if not p.get("rig")]
    # A host that only carries discovery servers has nothing for tt-launch (which refuses an empty deployment).
    if procs:
        (out / "deployment.json").write_text(json.dumps(deployment, indent=2) + "\n")
    elif (out / "deployment.json").exists():
        (out / "deployment.json").unlink()
    env = {
        "FASTRTPS_DEFAULT_PROFILES_FILE": str((out / "profile.xml").resolve()),
        "TT_DDS_PROFILE_FILE": str((out / "profile.xml").resolve()),
        "TT_DDS_PROFILE": profile,
        "TT_DOMAIN_ID": str(spec["domain_id"]),
        "TT_TIME_BASE": spec.get("time_base", "wall"),
        "TT_RIG_BACKEND": spec.get("rig_backend", "twin"),
    }
    if mechanism:
        env["TT_MECHANISM_FILE"] = str((out / mechanism).resolve())
    (out / "dds.env").write_text("".join(f"{k}={v}\n" for k, v in env.items()))
    for i, s in enumerate(spec["discovery_servers"]):
        if s["host"] != host["name"]:
            continue
        script = out / f'discovery-{s.get("name", SERVER_PROFILES[i])}.sh'
        script.write_text("#!/bin/sh\n# Discovery server " + str(i) + " of " + spec.get("name", "multihost")
                          + ", listening on " + f'{s["address"]}:{s.get("port", 11811)}' + ".\n"
                          'cd "$(dirname "$0")" && exec fastdds discovery -x "'
                          + SERVER_PROFILES[i] + '@$PWD/profile.xml"\n')
        script.chmod(0o755)


def main(argv):
    args = argv[1:]
    only = None
    if "--host" in args:
        i = args.index("--host")
        if i + 1 >= len(args):
            print("render.py: --host needs a name", file=sys.stderr)
            return 2
        only = args[i + 1]
        del args[i:i + 2]
    if len(args) != 2 or args[0] in ("-h", "--help"):
        print(__doc__, file=sys.stderr)
        return 2
    hosts_file, outdir = Path(args[0]), Path(args[1])
    try:
        spec = load(hosts_file)
    except HostsError as e:
        print(f"render.py: {hosts_file}: {e}", file=sys.stderr)
        return 2
    hosts = [h for h in spec["hosts"] if only is None or h["name"] == only]
    if not hosts:
        print(f"render.py: {hosts_file}: no host named \"{only}\"", file=sys.stderr)
        return 2
    for h in hosts:
        render_host(spec, hosts_file.parent, h, outdir / h["name"])
        print(outdir / h["name"])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
