#!/usr/bin/env python3
"""Looks for clear-text strings in the RTPS datagrams of a pcap file (tcpdump -i lo -w FILE udp).

usage: wire_check.py PCAP --needle TEXT [--needle TEXT ...]

Prints one JSON object: datagram counts per class and, per needle, in how many datagrams of each class it
occurs. Classes of an RTPS datagram:
  - "srtps": the whole RTPS message is protected (first submessage SRTPS_PREFIX, rtps_protection_kind);
  - "public": unprotected messages that DDS Security sends in the clear by design: the participant
    announcement (SPDP, writer 0x000100c2) and the authentication handshake (ParticipantStatelessMessage,
    writer 0x000201c3), which carries the certificate and the signed permissions document;
  - "other": any other RTPS message (SEDP, user data, heartbeats, ...); "plain_submessages" counts those of them
    that carry a submessage that is not SEC_PREFIX/SEC_BODY/SEC_POSTFIX (submessage protection) or Fast DDS's
    vendor submessage 0x80.
The secure profile must show no needle in "srtps" or "other"; the local profile shows them in "other".
Parsed with the standard library only (pcap, Ethernet or Linux cooked or raw IP, IPv4, UDP, RTPS).
"""
import argparse
import json
import struct
import sys

SPDP_WRITER = bytes.fromhex("000100c2")
STATELESS_WRITER = bytes.fromhex("000201c3")
DATA, DATA_FRAG = 0x15, 0x16
SRTPS_PREFIX = 0x33


def datagrams(path):
    """Yields the UDP payloads of a pcap file."""
    with open(path, "rb") as f:
        header = f.read(24)
        if len(header) < 24:
            raise ValueError(f"{path}: not a pcap file (too short)")
        magic = header[:4]
        if magic in (b"\xd4\xc3\xb2\xa1", b"\x4d\x3c\xb2\xa1"):
            endian = "<"
        elif magic in (b"\xa1\xb2\xc3\xd4", b"\xa1\xb2\x3c\x4d"):
            endian = ">"
        else:
            raise ValueError(f"{path}: not a pcap file (magic {magic.hex()}; pcapng is not supported)")
        linktype = struct.unpack(endian + "I", header[20:24])[0]
        while True:
            record = f.read(16)
            if len(record) < 16:
                return
            incl_len = struct.unpack(endian + "I", record[8:12])[0]
            frame = f.read(incl_len)
            if len(frame) < incl_len:
                return
            if linktype == 1:  # Ethernet (lo on Linux)
                if len(frame) < 14 or frame[12:14] != b"\x08\x00":
                    continue
                ip = frame[14:]
            elif linktype == 113:  # Linux cooked capture (tcpdump -i any)
                if len(frame) < 16 or frame[14:16] != b"\x08\x00":
                    continue
                ip = frame[16:]
            elif linktype in (101, 228, 12):  # raw IPv4
                ip = frame
            else:
                raise ValueError(f"{path}: link type {linktype} not supported")
            if len(ip) < 20 or ip[0] >> 4 != 4 or ip[9] != 17:
                continue
            ihl = (ip[0] & 0x0F) * 4
            yield ip[ihl + 8:]


SUBMESSAGE_NAMES = {0x01: "PAD", 0x06: "ACKNACK", 0x07: "HEARTBEAT", 0x08: "GAP", 0x09: "INFO_TS", 0x0c: "INFO_SRC",
                    0x0e: "INFO_DST", 0x12: "NACK_FRAG", 0x13: "HEARTBEAT_FRAG", 0x15: "DATA", 0x16: "DATA_FRAG",
                    0x30: "SEC_BODY", 0x31: "SEC_PREFIX", 0x32: "SEC_POSTFIX", 0x33: "SRTPS_PREFIX",
                    0x34: "SRTPS_POSTFIX"}


def submessages(payload):
    """The submessage kinds of an RTPS message, DATA with its writer entity id (for the summary of 'other')."""
    kinds, offset = [], 20
    while offset + 4 <= len(payload):
        sub_id, flags = payload[offset], payload[offset + 1]
        length = struct.unpack(("<" if flags & 0x01 else ">") + "H", payload[offset + 2:offset + 4])[0]
        name = SUBMESSAGE_NAMES.get(sub_id, hex(sub_id))
        if sub_id in (DATA, DATA_FRAG) and offset + 16 <= len(payload):
            name += "(" + payload[offset + 12:offset + 16].hex() + ")"
        if name not in ("INFO_TS", "INFO_DST", "PAD"):
            kinds.append(name)
        if length == 0:
            break
        offset += 4 + length
    return "+".join(kinds)


def classify(payload):
    """'srtps', 'public', 'other' or None (not RTPS)."""
    if len(payload) < 20 or payload[:4] != b"RTPS":
        return None
    offset = 20
    first = True
    public = False
    while offset + 4 <= len(payload):
        sub_id, flags = payload[offset], payload[offset + 1]
        endian = "<" if flags & 0x01 else ">"
        length = struct.unpack(endian + "H", payload[offset + 2:offset + 4])[0]
        body = payload[offset + 4:] if length == 0 else payload[offset + 4:offset + 4 + length]
        if first and sub_id == SRTPS_PREFIX:
            return "srtps"
        first = False
        if sub_id in (DATA, DATA_FRAG) and len(body) >= 12 and body[8:12] in (SPDP_WRITER, STATELESS_WRITER):
            public = True
        if length == 0:
            break
        offset += 4 + length
    return "public" if public else "other"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pcap")
    parser.add_argument("--needle", action="append", default=[], help="text to look for (repeatable)")
    args = parser.parse_args()
    if not args.needle:
        parser.error("give at least one --needle")
    counts = {"srtps": 0, "public": 0, "other": 0, "not_rtps": 0}
    other_kinds = {}
    plain = 0  # "other" datagrams with a submessage in the clear (DATA, DATA_FRAG, HEARTBEAT, ACKNACK, GAP, ...)
    found = {n: {"srtps": 0, "public": 0, "other": 0, "not_rtps": 0} for n in args.needle}
    encoded = {n: n.encode() for n in args.needle}
    try:
        for payload in datagrams(args.pcap):
            kind = classify(payload) or "not_rtps"
            counts[kind] += 1
            if kind == "other":
                k = submessages(payload)
                other_kinds[k] = other_kinds.get(k, 0) + 1
                if any(not (n.startswith("SEC_") or n == "0x80") for n in k.split("+") if n):
                    plain += 1
            for n, raw in encoded.items():
                if raw in payload:
                    found[n][kind] += 1
    except (OSError, ValueError) as e:
        print(f"wire_check: {e}", file=sys.stderr)
        return 2
    top = dict(sorted(other_kinds.items(), key=lambda kv: -kv[1])[:8])
    print(json.dumps({"datagrams": counts, "plain_submessages": plain, "needles": found, "other_kinds": top}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
