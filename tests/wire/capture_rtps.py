"""A capture of the RTPS datagrams on loopback, for the seed corpus of a fuzzer of rustdds's
receive path (vendor/rustdds/fuzz/corpus/). Standard library only; written without any code of
this project's Rust side.

    python3 tests/wire/capture_rtps.py OUT_DIR SECONDS [--max N] [--per-key K]
                                       [--max-bytes B] [--replace] [--index TSV]
    python3 tests/wire/capture_rtps.py --describe DIR   # counts of a corpus: by vendor, by kind

Listens on interface `lo` with an AF_PACKET raw socket (needs CAP_NET_RAW: run it as root of a
private network namespace, launch_scripts/netns.sh, in the SAME call as the node and its peers)
for SECONDS, or until SIGINT / SIGTERM. It parses Ethernet (on lo: 14 bytes, zero addresses and
the ethertype) / IPv4 (fragments reassembled) or IPv6 / UDP, skips the outgoing copy lo shows of
each packet (PACKET_OUTGOING), and keeps UDP payloads that start with b'RTPS'.

What it keeps: datagrams are grouped by a key: the sender's vendor id (RTPS header), the
sequence of submessage ids in the datagram, and the roles of the writers its submessages are
about (DATA / DATA_FRAG / HEARTBEAT / GAP / HEARTBEAT_FRAG: a writer of the sender; ACKNACK /
NACK_FRAG: one of the INFO_DST participant): "builtin" (SPDP, SEDP, ...), or by topic name as
learned from the SEDP announcements seen so far, "rt" (topic), "rq" (service request), "rr"
(service reply), "topic" (another name), "user" (not known); and for the writers of its DATA
and DATA_FRAG the topic name itself. So a set_parameters request, a list_parameters request,
their replies and a state sample of the same submessage shape are five keys, not one. Of each key it keeps
at most K (default 3) distinct datagrams (byte-identical ones count once): first ones about
other writers (spread over the first 16 such: the first, the last, the middle, ...), then
others. At the end it picks round-robin (the first datagram of every key, then the second,
...; within a round the vendors in turn, each one's rarest key first) until N files (default
200) or B bytes in total (default 1000000), and writes them, in capture order, as

    OUT_DIR/<index>-<vendor>-<kinds>.bin     e.g. 017-010f-0e_09_15_80.bin

<index> the file's rank in capture order (3 digits, more past 999), <vendor> the 2 vendor id
bytes in hex (0112 rustdds, 010f Fast DDS, 0110 Cyclone DDS), <kinds> the submessage ids in hex
joined by '_' (runs written `15x12` and the rest cut to `_more` when the name would pass 150
characters). Each file is one whole UDP payload (at most 65507 bytes). OUT_DIR is created; with
.bin files already in it, it refuses unless --replace (which deletes them first).

With --index TSV (best kept outside OUT_DIR: a fuzzer takes every file there as an input) it
also writes one line per file kept: size, vendor, submessage names, and the writers the file is
about, by topic name as learned from the SEDP announcements seen during the capture.

Prints "capture_rtps: listening on lo" on stderr once the socket is bound, and one summary line
on stderr at the end: datagrams seen, RTPS datagrams, keys, files kept and bytes, by vendor.
"""
import argparse
import hashlib
import os
import select
import signal
import socket
import struct
import sys
import time

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4
MAX_UDP_PAYLOAD = 65507
HOLD_BYTES = 64 << 20  # what is held in memory for the final choice, at most
HOLD_PER_KEY = 16  # datagrams about distinct writers held per key to choose from, at most

VENDORS = {
    0x0101: "RTI Connext", 0x0102: "OpenSplice", 0x0103: "OpenDDS", 0x0104: "MilDDS",
    0x0105: "InterCOM", 0x0106: "CoreDX", 0x0107: "Vortex Lite", 0x0108: "Vortex Cafe",
    0x0109: "Vortex Gateway", 0x010a: "Kongsberg", 0x010b: "TwinOaks", 0x010c: "Lakota",
    0x010d: "Hitachi", 0x010e: "RedHawk", 0x010f: "Fast DDS", 0x0110: "Cyclone DDS",
    0x0111: "GurumDDS", 0x0112: "rustdds", 0x0113: "Zhenrong", 0x0114: "Dust DDS",
}

KINDS = {
    0x01: "PAD", 0x06: "ACKNACK", 0x07: "HEARTBEAT", 0x08: "GAP", 0x09: "INFO_TS",
    0x0c: "INFO_SRC", 0x0d: "INFO_REPLY_IP4", 0x0e: "INFO_DST", 0x0f: "INFO_REPLY",
    0x12: "NACK_FRAG", 0x13: "HEARTBEAT_FRAG", 0x15: "DATA", 0x16: "DATA_FRAG",
    0x30: "SEC_BODY", 0x31: "SEC_PREFIX", 0x32: "SEC_POSTFIX", 0x33: "SRTPS_PREFIX",
    0x34: "SRTPS_POSTFIX",
}

# Submessages that name a writer, and where its entity id is in the body (after the 4-byte
# submessage header): DATA / DATA_FRAG have extraFlags, octetsToInlineQos, readerId, writerId;
# the others readerId, writerId.
WRITER_ID_AT = {0x15: 8, 0x16: 8, 0x07: 4, 0x08: 4, 0x06: 4, 0x12: 4, 0x13: 4}


def vendor_name(v):
    return VENDORS.get(v, "vendor-specific" if v >= 0x8000 else "unknown")


def kind_name(k):
    return KINDS.get(k, "vendor-specific" if k >= 0x80 else "unknown")


def parse_rtps(p):
    """(vendor id, [submessage ids]) of an RTPS message; the walk stops at the first submessage
    whose length runs past the end (a truncated one still counts)."""
    return struct.unpack_from(">H", p, 6)[0], [kind for kind, _, _ in submessages(p)]


def submessages(p):
    """(kind, flags, body) of each submessage of an RTPS message."""
    off = 20
    while off + 4 <= len(p):
        kind, flags = p[off], p[off + 1]
        length = struct.unpack_from("<H" if flags & 1 else ">H", p, off + 2)[0]
        if length == 0 and kind not in (0x01, 0x09):
            length = len(p) - off - 4
        yield kind, flags, p[off + 4:off + 4 + length]
        off += 4 + length


def endpoint_guids(p, kinds=WRITER_ID_AT):
    """The GUIDs (16 bytes) of the writers a message is about: DATA, DATA_FRAG, HEARTBEAT, GAP,
    HEARTBEAT_FRAG name a writer of the source participant (the header's, or INFO_SRC's);
    ACKNACK and NACK_FRAG a writer of the destination (INFO_DST's), when one is given. Only the
    submessages of `kinds` count."""
    src, dst, out = p[8:20], None, []
    for kind, _, body in submessages(p):
        if kind == 0x0c and len(body) >= 20:
            src = body[8:20]
        elif kind == 0x0e and len(body) >= 12:
            dst = body[:12] if body[:12] != bytes(12) else None
        elif kind in kinds and len(body) >= WRITER_ID_AT[kind] + 4:
            prefix = dst if kind in (0x06, 0x12) else src
            if prefix is not None:
                g = prefix + body[WRITER_ID_AT[kind]:WRITER_ID_AT[kind] + 4]
                if g not in out:
                    out.append(g)
    return out


def sedp_topics(p):
    """(endpoint GUID, topic name) of each SEDP publication / subscription DATA in a message
    (writers 0x000003c2 / 0x000004c2; the payload a PL_CDR parameter list)."""
    out = []
    for kind, flags, body in submessages(p):
        if kind != 0x15 or len(body) < 20 or body[8:12] not in (b"\0\0\3\xc2", b"\0\0\4\xc2"):
            continue
        e = "<" if flags & 1 else ">"
        at = 4 + struct.unpack_from(e + "H", body, 2)[0]
        if flags & 0x02:  # inline QoS first: a parameter list up to PID_SENTINEL
            while at + 4 <= len(body):
                pid, plen = struct.unpack_from(e + "HH", body, at)
                at += 4 + plen
                if pid == 0x0001:
                    break
        if not flags & 0x04 or at + 4 > len(body):
            continue
        e = "<" if body[at + 1] & 1 else ">"  # PL_CDR_LE 0x0003, PL_CDR_BE 0x0002
        at += 4
        guid = topic = None
        while at + 4 <= len(body):
            pid, plen = struct.unpack_from(e + "HH", body, at)
            value = body[at + 4:at + 4 + plen]
            at += 4 + plen
            if pid == 0x0001:
                break
            if pid == 0x005a and len(value) >= 16:
                guid = value[:16]
            elif pid == 0x0005 and len(value) >= 4:
                n = struct.unpack_from(e + "I", value)[0]
                topic = value[4:4 + n].rstrip(b"\0").decode("utf-8", "replace")
        if guid and topic:
            out.append((guid, topic))
    return out


BUILTIN = {0x000100c2: "SPDP", 0x000003c2: "SEDP publications", 0x000004c2: "SEDP subscriptions",
           0x000200c2: "participant message", 0x000300c3: "type lookup request",
           0x000301c3: "type lookup reply", 0xff0003c2: "secure SEDP publications",
           0xff0004c2: "secure SEDP subscriptions", 0xff0200c2: "secure participant message",
           0x000201c3: "participant stateless message",
           0x000202c3: "participant volatile message"}


def writer_label(guid, topics):
    entity = struct.unpack(">I", guid[12:])[0]
    if entity in BUILTIN:
        return BUILTIN[entity]
    return topics.get(guid, f"?{entity:08x}" if entity & 0xc0 != 0xc0 else f"builtin {entity:08x}")


def kinds_label(kinds, limit=150):
    label = "_".join(f"{k:02x}" for k in kinds)
    if len(label) <= limit:
        return label
    runs = []
    for k in kinds:
        if runs and runs[-1][0] == k:
            runs[-1][1] += 1
        else:
            runs.append([k, 1])
    label = "_".join(f"{k:02x}" if n == 1 else f"{k:02x}x{n}" for k, n in runs)
    if len(label) <= limit:
        return label
    return label[:limit - 5].rsplit("_", 1)[0] + "_more"


class Reassembler:
    """IPv4 fragments to whole datagrams (only needed when a sender passes the lo MTU)."""

    def __init__(self, keep=256):
        self.parts, self.keep = {}, keep

    def add(self, key, offset, more, data):
        entry = self.parts.setdefault(key, {"pieces": {}, "total": None})
        entry["pieces"][offset] = data
        if not more:
            entry["total"] = offset + len(data)
        if len(self.parts) > self.keep:  # the oldest half-assembled datagram goes
            self.parts.pop(next(iter(self.parts)))
        if entry["total"] is None:
            return None
        out, at = bytearray(), 0
        for o in sorted(entry["pieces"]):
            if o > at:
                return None  # a hole
            piece = entry["pieces"][o]
            out += piece[at - o:]
            at = max(at, o + len(piece))
        if at < entry["total"]:
            return None
        self.parts.pop(key, None)
        return bytes(out[:entry["total"]])


def udp_payload(frame, frags):
    """The UDP payload of an Ethernet frame, or None."""
    if len(frame) < 14:
        return None
    ethertype = struct.unpack_from(">H", frame, 12)[0]
    ip = frame[14:]
    if ethertype == 0x0800 and len(ip) >= 20 and ip[0] >> 4 == 4:
        ihl = (ip[0] & 0x0f) * 4
        total = struct.unpack_from(">H", ip, 2)[0]
        ident, frag = struct.unpack_from(">HH", ip, 4)
        if ip[9] != 17 or ihl < 20 or total < ihl:
            return None
        body = ip[ihl:total]
        offset, more = (frag & 0x1fff) * 8, bool(frag & 0x2000)
        if offset or more:
            body = frags.add((ip[12:16], ip[16:20], ident), offset, more, body)
            if body is None:
                return None
    elif ethertype == 0x86dd and len(ip) >= 40 and ip[6] == 17:
        body = ip[40:40 + struct.unpack_from(">H", ip, 4)[0]]
    else:
        return None
    if len(body) < 8:
        return None
    udp_len = struct.unpack_from(">H", body, 4)[0]
    return body[8:udp_len] if udp_len >= 8 else body[8:]


class Corpus:
    def __init__(self, per_key):
        self.per_key = per_key
        self.keys = {}  # key -> {"first": n, "count": n, "held": [(n, payload, writer GUIDs)]}
        self.spare = {}  # key -> [(n, payload, writer GUIDs)]: distinct, writers already held
        self.digests = set()
        self.held_bytes = 0
        self.seen = self.rtps = 0
        self.by_vendor = {}
        self.topics = {}  # endpoint GUID -> topic name, from the SEDP DATA seen

    def role(self, guid):
        """What a writer is: "builtin" (SPDP, SEDP, ...), or its topic's ROS 2 prefix ("rt"
        topic, "rq" request, "rr" reply), "topic" for another name, "user" when not known (yet)."""
        if guid[15] & 0xc0 == 0xc0:
            return "builtin"
        topic = self.topics.get(guid)
        if topic is None:
            return "user"
        head = topic.split("/", 1)[0]
        return head if head in ("rt", "rq", "rr") and "/" in topic else "topic"

    def add(self, payload):
        self.rtps += 1
        try:
            self.topics.update(sedp_topics(payload))
            guids = endpoint_guids(payload)
            data_guids = endpoint_guids(payload, (0x15, 0x16))
        except (struct.error, IndexError):
            guids = data_guids = []
        vendor, kinds = parse_rtps(payload)
        self.by_vendor[vendor] = self.by_vendor.get(vendor, 0) + 1
        roles = {self.role(g) for g in guids}
        roles |= {self.topics[g] for g in data_guids if g in self.topics}
        key = (vendor, tuple(kinds), tuple(sorted(roles)))
        entry = self.keys.setdefault(key, {"first": self.rtps, "count": 0, "held": []})
        entry["count"] += 1
        digest = hashlib.sha1(payload).digest()
        if digest in self.digests or len(payload) > MAX_UDP_PAYLOAD:
            return
        if self.held_bytes + len(payload) > HOLD_BYTES:
            return
        held = entry["held"]
        item = (self.rtps, payload, tuple(guids))
        if any(h[2] == item[2] for h in held):
            spare = self.spare.setdefault(key, [])
            if len(spare) >= self.per_key:
                return
            spare.append(item)
        elif len(held) < HOLD_PER_KEY:
            held.append(item)
        else:
            return
        self.digests.add(digest)
        self.held_bytes += len(payload)

    def options(self, key):
        """Up to per_key datagrams of `key`: first those about other writers (of the first
        HOLD_PER_KEY such, spread over them: the first, the last, the middle, ...), then others."""
        held, spread = list(self.keys[key]["held"]), []
        while held:
            spread.append(held.pop(0))
            if held:
                spread.append(held.pop())
            if held:
                spread.append(held.pop(len(held) // 2))
        return (spread + self.spare.get(key, []))[:self.per_key]

    def choose(self, max_files, max_bytes):
        """Round-robin: the first datagram of every key, then the second, ...; within a round,
        the vendors in turn, each one's rarest key first."""
        options = {key: self.options(key) for key in self.keys}
        by_vendor = {}
        for key in sorted(self.keys, key=lambda k: (self.keys[k]["count"], self.keys[k]["first"])):
            by_vendor.setdefault(key[0], []).append(key)
        order = []
        queues = [list(q) for q in by_vendor.values()]
        while queues:
            order += [q.pop(0) for q in queues]
            queues = [q for q in queues if q]
        chosen, total = [], 0
        for rank in range(self.per_key):
            for key in order:
                if len(chosen) >= max_files:
                    break
                if rank < len(options[key]):
                    item = options[key][rank]
                    if total + len(item[1]) <= max_bytes:
                        chosen.append((key, item))
                        total += len(item[1])
        return sorted(chosen, key=lambda c: c[1][0])


def capture(args):
    out_dir = args.out_dir
    os.makedirs(out_dir, exist_ok=True)
    old = [f for f in os.listdir(out_dir) if f.endswith(".bin")]
    if old and not args.replace:
        sys.exit(f"capture_rtps: {out_dir} already holds {len(old)} .bin files (--replace)")
    for f in old:
        os.remove(os.path.join(out_dir, f))

    sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
    for opt in (getattr(socket, "SO_RCVBUFFORCE", 33), socket.SO_RCVBUF):
        try:
            sock.setsockopt(socket.SOL_SOCKET, opt, 32 << 20)
            break
        except OSError:
            pass
    sock.bind(("lo", 0))
    stop = [False]

    def on_signal(*_):
        stop[0] = True
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    print("capture_rtps: listening on lo", file=sys.stderr, flush=True)

    corpus, frags = Corpus(args.per_key), Reassembler()
    end = time.monotonic() + args.seconds
    while not stop[0]:
        left = end - time.monotonic()
        if left <= 0:
            break
        try:
            ready, _, _ = select.select([sock], [], [], min(left, 0.2))
        except InterruptedError:
            continue
        if not ready:
            continue
        frame, addr = sock.recvfrom(1 << 17)
        if addr[2] == PACKET_OUTGOING:  # lo shows each packet twice: sent, then received
            continue
        corpus.seen += 1
        payload = udp_payload(frame, frags)
        if payload is not None and len(payload) >= 20 and payload[:4] == b"RTPS":
            corpus.add(payload)
    sock.close()

    chosen = corpus.choose(args.max, args.max_bytes)
    index_rows = []
    kept, kept_bytes = {}, 0
    width = max(3, len(str(len(chosen) - 1)))
    for index, ((vendor, kinds, _), (_, payload, _)) in enumerate(chosen):
        name = f"{index:0{width}d}-{vendor:04x}-{kinds_label(kinds)}.bin"
        with open(os.path.join(out_dir, name), "wb") as f:
            f.write(payload)
        kept[vendor] = kept.get(vendor, 0) + 1
        try:
            writers = [writer_label(g, corpus.topics) for g in endpoint_guids(payload)]
        except (struct.error, IndexError):
            writers = []
        index_rows.append(f"{name}\t{len(payload)}\t{vendor_name(vendor)}\t"
                          f"{' '.join(kind_name(k) for k in kinds)}\t{', '.join(writers)}")
        kept_bytes += len(payload)
    if args.index:
        with open(args.index, "w") as f:
            f.write("file\tbytes\tvendor\tsubmessages\twriters (topic, or builtin endpoint)\n")
            f.write("".join(r + "\n" for r in index_rows))
    vendors = ", ".join(f"{v:04x} {vendor_name(v)} {n} seen {kept.get(v, 0)} kept"
                        for v, n in sorted(corpus.by_vendor.items()))
    print(f"capture_rtps: {corpus.seen} packets, {corpus.rtps} RTPS datagrams, "
          f"{len(corpus.keys)} keys; kept {len(chosen)} files, {kept_bytes} bytes in {out_dir}; "
          f"by vendor: {vendors or 'none'}", file=sys.stderr, flush=True)


def describe(directory):
    """Counts of a corpus directory, from the files themselves: files, bytes, by vendor, by
    submessage kind (datagrams containing it / submessages in all)."""
    files = sorted(f for f in os.listdir(directory) if f.endswith(".bin"))
    total, vendors, with_kind, kind_count = 0, {}, {}, {}
    for f in files:
        with open(os.path.join(directory, f), "rb") as fh:
            p = fh.read()
        total += len(p)
        vendor, kinds = parse_rtps(p)
        vendors[vendor] = vendors.get(vendor, 0) + 1
        for k in set(kinds):
            with_kind[k] = with_kind.get(k, 0) + 1
        for k in kinds:
            kind_count[k] = kind_count.get(k, 0) + 1
    print(f"{len(files)} files, {total} bytes")
    print("vendor | files")
    for v, n in sorted(vendors.items()):
        print(f"{v >> 8:02x}.{v & 0xff:02x} {vendor_name(v)} | {n}")
    print("submessage | files containing it | submessages")
    for k in sorted(with_kind):
        print(f"0x{k:02x} {kind_name(k)} | {with_kind[k]} | {kind_count[k]}")


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--describe":
        describe(sys.argv[2])
        return
    ap = argparse.ArgumentParser(description="RTPS datagrams on lo to a fuzz seed corpus")
    ap.add_argument("out_dir")
    ap.add_argument("seconds", type=float)
    ap.add_argument("--max", type=int, default=200, help="files at most (200)")
    ap.add_argument("--per-key", type=int, default=3, help="distinct datagrams per key (3)")
    ap.add_argument("--max-bytes", type=int, default=1_000_000, help="bytes in all (1000000)")
    ap.add_argument("--replace", action="store_true", help="delete OUT_DIR/*.bin first")
    ap.add_argument("--index", metavar="TSV", help="also write a table of the files kept: size, "
                    "vendor, submessages, the writers they are about (topic names from SEDP)")
    capture(ap.parse_args())


if __name__ == "__main__":
    main()
