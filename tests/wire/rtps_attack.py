"""A raw-RTPS attacker of blade_node: single hand-made datagrams that a buggy or malicious
process on the domain could send, each aimed at one defect of the node's DDS (rustdds), and a
user's view of whether the node survived. Written without any code of this project's Rust side.

    python3 tests/wire/rtps_attack.py MODE SECONDS

MODE (what is sent, from this process's own UDP socket, RTPS 2.3, little-endian submessages,
each datagram INFO_DST(node's prefix) + the submessage):
    datafrag_spdp   DATA_FRAG to the SPDP reader (0x000100c7, writer 0x000100c2) from a random
                    prefix: SN 1, fragment 1 of 1024 bytes, sampleSize 0xFFFFFFFF; to the node's
                    metatraffic unicast locator and to the SPDP multicast group
    datafrag_sedp   the same to the SEDP publications reader (0x000003c7, writer 0x000003c2)
    datafrag_flood  20 DATA_FRAGs of sampleSize 256 MiB from 20 random prefixes (SPDP reader,
                    metatraffic unicast only)
    nackfrag_zero   NACK_FRAG from our matched Cyclone reader of rt/clock to the node's writer:
                    fragment set base 0, 1 bit (fragment number 0); 3 of them, rising counts
    nackfrag_huge   the same with base 0xFFFFFF00, 32 bits all set
    gap_huge        GAP from our matched Cyclone writer of rt/disc_speed_cmd to the node's
                    reader: first gapStart 5 (above the reader's ack_base 1: the branch that
                    marks every SN up to the base), then gapStart 1; gapList base 2^62, 0 bits
    gap_loop        only the gapStart 5 one;   gap_skip: only the gapStart 1 one
    heartbeat_huge  HEARTBEAT from our matched writer: firstSN 1, lastSN 2^62, count 0x7fff0000,
                    final flag clear
    soak            for the whole of SECONDS, 2000 datagrams a second of all of the above with
                    random sizes and numbers, and captured datagrams with bytes flipped
                    (benches/flood_soak.rs, BLADE_FLOOD_KIND=rtps)
    none            nothing (a control run)
The matched modes spoof this process's Cyclone participant (its GUID prefix in the RTPS header)
and go to the node's default (user) unicast locator. GUIDs come from Cyclone: ours from
get_guid(), the node's endpoints from get_matched_publication_data / _subscription_data.

The node is found by its SPDP announcement (multicast 239.255.0.1, port 7400 + 250 * domain):
the one with rustdds' vendor id 01.12 whose prefix is not our Cyclone participant's. SECONDS is
the observation after the attack (discovery, about 1-3 s, comes before it): the node's rt/state
samples are counted and its get_simulation_state service is called every 0.5 s (0.45 s to
answer). With env NODE_PID, the node's /proc status is read every 50 ms: VmRSS (kB) and whether
it still runs (a zombie is dead). Prints one JSON object on stdout: mode, node_prefix,
own_prefix, node_spdp (its GUID and locators), our_endpoint / node_endpoint (matched modes),
sent, sent_to, states_before, states_after, states_late (in the window's second half), calls,
answered, answered_late, rss_before_kb, rss_max_kb, rss_end_kb (null once dead), alive,
alive_before, died_after_s, rss_series ([s, kB] every 0.5 s). Exits 2 (the reason on stderr)
when the node's SPDP or a match never shows up. With env RTPS_ATTACK_OBSERVE=process
(the DATA_FRAG modes only) no Cyclone peer is started and only the node's process is watched:
for a node under DDS Security, which talks to no unsecured peer. Run it in the same private
network namespace and ROS_DOMAIN_ID as the node (launch_scripts/netns.sh).
"""
import json
import os
import socket
import struct
import sys
import threading
import time

import blade_types as bt
from control_peer import Peer
from jsonout import clean

SPDP_GROUP = "239.255.0.1"
RUSTDDS = b"\x01\x12"
CYCLONE = b"\x01\x10"
SPDP_W, SPDP_R = bytes.fromhex("000100c2"), bytes.fromhex("000100c7")
SEDP_PUB_W, SEDP_PUB_R = bytes.fromhex("000003c2"), bytes.fromhex("000003c7")
PID_SENTINEL, PID_DEFAULT_UNICAST, PID_METATRAFFIC_UNICAST, PID_PARTICIPANT_GUID = 1, 0x31, 0x32, 0x50
INFO_DST, DATA, DATA_FRAG, NACK_FRAG, GAP, HEARTBEAT = 0x0E, 0x15, 0x16, 0x12, 0x08, 0x07


def fail(msg):
    print(f"rtps_attack: {msg}", file=sys.stderr)
    sys.exit(2)


# ---------------------------------------------------------------------------------------------
# Wire format.

def header(prefix, vendor=CYCLONE):
    return b"RTPS" + bytes([2, 3]) + vendor + prefix


def sub(kind, body, flags=0):
    """A submessage, little-endian (E flag set)."""
    return struct.pack("<BBH", kind, flags | 1, len(body)) + body


def sn(n):
    return struct.pack("<iI", n >> 32, n & 0xFFFFFFFF)


def bitmap(num_bits, bits):
    """numBits and the bitmap words of an RTPS number set: bit i is the MSB-first bit of word
    i // 32."""
    words = [0] * ((num_bits + 31) // 32)
    for i in bits:
        words[i // 32] |= 1 << (31 - i % 32)
    return struct.pack("<I", num_bits) + b"".join(struct.pack("<I", w) for w in words)


def message(src_prefix, dst_prefix, submessage):
    return header(src_prefix) + sub(INFO_DST, dst_prefix) + submessage


def data_frag(reader, writer, sample_size, fragment_size=1024):
    payload = b"\x00\x03\x00\x00" + os.urandom(fragment_size - 4)
    body = (struct.pack("<HH", 0, 28) + reader + writer + sn(1)
            + struct.pack("<IHHI", 1, 1, fragment_size, sample_size) + payload)
    return sub(DATA_FRAG, body)


def nack_frag(reader, writer, writer_sn, base, num_bits, bits, count):
    body = reader + writer + sn(writer_sn) + struct.pack("<I", base) + bitmap(num_bits, bits)
    return sub(NACK_FRAG, body + struct.pack("<I", count))


def gap(reader, writer, start, base):
    return sub(GAP, reader + writer + sn(start) + sn(base) + bitmap(0, []))


def heartbeat(reader, writer, first, last, count):
    return sub(HEARTBEAT, reader + writer + sn(first) + sn(last) + struct.pack("<I", count))


def parameters(buf, little):
    """{pid: [value, ...]} of a ParameterList, up to PID_SENTINEL."""
    out, i, e = {}, 0, "<" if little else ">"
    while i + 4 <= len(buf):
        pid, length = struct.unpack_from(e + "HH", buf, i)
        if pid == PID_SENTINEL:
            break
        out.setdefault(pid & 0x3FFF, []).append(buf[i + 4:i + 4 + length])
        i += 4 + length
    return out


def locators(values, little):
    """UDPv4 (address, port) of locator parameters."""
    out = []
    for v in values:
        if len(v) >= 24:
            kind, port = struct.unpack_from("<iI" if little else ">iI", v, 0)
            if kind == 1:
                out.append((socket.inet_ntoa(v[20:24]), port))
    return out


def parse_spdp(dgram):
    """(vendor, prefix, {participant_guid, metatraffic, default}) of an SPDP DATA, or None."""
    if len(dgram) < 20 or dgram[:4] != b"RTPS":
        return None
    vendor, prefix, i = dgram[6:8], dgram[8:20], 20
    while i + 4 <= len(dgram):
        kind, flags = dgram[i], dgram[i + 1]
        (length,) = struct.unpack_from("<H" if flags & 1 else ">H", dgram, i + 2)
        body = dgram[i + 4:i + 4 + length] if length else dgram[i + 4:]
        i += 4 + (length or len(dgram))
        if kind != DATA or len(body) < 20 or body[8:12] != SPDP_W:
            continue
        e = "<" if flags & 1 else ">"
        (to_qos,) = struct.unpack_from(e + "H", body, 2)
        j = 4 + to_qos
        if flags & 0x02:  # inline QoS: skip to its sentinel
            while j + 4 <= len(body):
                pid, plen = struct.unpack_from(e + "HH", body, j)
                j += 4 + plen
                if pid == PID_SENTINEL:
                    break
        if not flags & 0x04 or j + 4 > len(body):  # no serialized data
            continue
        little = body[j + 1] in (0x01, 0x03)  # CDR_LE / PL_CDR_LE
        p = parameters(body[j + 4:], little)
        guid = p.get(PID_PARTICIPANT_GUID, [b""])[0]
        return vendor, prefix, {"participant_guid": guid.hex() if guid else None,
                                "metatraffic": locators(p.get(PID_METATRAFFIC_UNICAST, []), little),
                                "default": locators(p.get(PID_DEFAULT_UNICAST, []), little)}
    return None


def spdp_socket(port):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    if hasattr(socket, "SO_REUSEPORT"):
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    s.bind(("", port))
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
                 socket.inet_aton(SPDP_GROUP) + socket.inet_aton("0.0.0.0"))
    s.setblocking(False)
    return s


def find_node(s, own_prefix, pump, timeout):
    """The node's SPDP: (prefix, info). Pumps the Cyclone peer meanwhile."""
    end, seen = time.time() + timeout, set()
    while time.time() < end:
        try:
            dgram = s.recv(65536)
        except BlockingIOError:
            pump(0.01)
            continue
        got = parse_spdp(dgram)
        if got is None:
            continue
        vendor, prefix, info = got
        seen.add((vendor.hex(), prefix.hex()))
        if vendor == RUSTDDS and prefix != own_prefix and info["metatraffic"] and info["default"]:
            return prefix, info
    fail(f"no SPDP announcement of a rustdds participant within {timeout} s "
         f"(seen: {sorted(seen)}); is the node running in this network namespace and domain?")


# ---------------------------------------------------------------------------------------------
# The node's process.

def proc(pid):
    """(alive, VmRSS kB) of process `pid` (a zombie counts as dead)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            status = f.read()
    except OSError:
        return False, None
    state = rss = None
    for line in status.splitlines():
        if line.startswith("State:"):
            state = line.split()[1]
        elif line.startswith("VmRSS:"):
            rss = int(line.split()[1])
    return state not in ("Z", "X"), rss


def wait_until(cond, timeout, what, pump):
    end = time.time() + timeout
    while time.time() < end:
        v = cond()
        if v:
            return v
        pump(0.05)
    fail(f"{what} within {timeout} s")


def of_node(endpoints, prefix):
    """The 16-byte GUIDs among `endpoints` (DcpsEndpoint) that belong to the node."""
    return [e.key.bytes for e in endpoints if e is not None and e.key.bytes[:12] == prefix]


CORPUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "vendor",
                      "rustdds", "fuzz", "corpus")
SOAK_RATE = 2000  # datagrams a second


def soak_sender(state, tx, node_prefix, own_prefix, matched, meta, user, seconds):
    """For `seconds` (bounded), SOAK_RATE datagrams a second, each one of: a DATA_FRAG of a
    random declared size (up to 2^32 - 1) from a random prefix to the SPDP, SEDP or a user
    reader; a NACK_FRAG, GAP or HEARTBEAT of random numbers from our matched endpoints; a
    captured datagram (vendor/rustdds/fuzz/corpus) from a random prefix with bytes flipped."""
    import random
    rng = random.Random(0x5eed)
    corpus = []
    if os.path.isdir(CORPUS):
        for name in sorted(os.listdir(CORPUS)):
            if name.endswith(".bin"):
                with open(os.path.join(CORPUS, name), "rb") as f:
                    corpus.append(f.read())
    end = time.time() + seconds
    period = 1.0 / SOAK_RATE
    nxt = time.time()
    # RTPS_SOAK_KINDS=0,1,...: only these kinds (0 DATA_FRAG, 1 NACK_FRAG, 2 GAP, 3 HEARTBEAT,
    # 4 and 5 captured datagrams), to find which one costs what.
    kinds = [int(k) for k in os.environ.get("RTPS_SOAK_KINDS", "0,1,2,3,4,5").split(",")]
    while not state["stop"] and time.time() < end:
        k = rng.choice(kinds)
        sn_ = rng.choice([1, 2, 1 << 31, 1 << 62, rng.randrange(1, 1 << 40)])
        if k == 0:
            r, w = rng.choice([(SPDP_R, SPDP_W), (SEDP_PUB_R, SEDP_PUB_W),
                               (matched["node_reader"][12:], matched["writer"][12:])])
            size = rng.choice([0xFFFFFFFF, 256 << 20, rng.randrange(1025, 1 << 32)])
            d, dest = message(os.urandom(12), node_prefix, data_frag(r, w, size)), meta
            if r not in (SPDP_R, SEDP_PUB_R):
                d, dest = message(own_prefix, node_prefix, data_frag(r, w, size)), user
        elif k == 1:
            base = rng.choice([0, 1, 0xFFFFFF00, rng.randrange(1 << 32)])
            d = message(own_prefix, node_prefix,
                        nack_frag(matched["ours"][12:], matched["node"][12:], sn_, base, 32,
                                  range(rng.randrange(33)), rng.randrange(1 << 31)))
            dest = user
        elif k == 2:
            d = message(own_prefix, node_prefix,
                        gap(matched["node_reader"][12:], matched["writer"][12:],
                            rng.randrange(1, 1 << 20), sn_))
            dest = user
        elif k == 3:
            d = message(own_prefix, node_prefix,
                        heartbeat(matched["node_reader"][12:], matched["writer"][12:],
                                  rng.randrange(1, 1 << 20), sn_, rng.randrange(1 << 31)))
            dest = user
        elif corpus:
            b = bytearray(rng.choice(corpus))
            b[8:20] = os.urandom(12)
            for _ in range(rng.randrange(1, 8)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            d, dest = bytes(b), rng.choice([meta, user])
        else:
            continue
        try:
            tx.sendto(d, dest)
            state["sent"] += 1
        except OSError:
            pass
        nxt += period
        delay = nxt - time.time()
        if delay > 0:
            time.sleep(delay)


class Observer:
    """Stands in for the Cyclone peer with RTPS_ATTACK_OBSERVE=process: no states, no calls."""
    states = []

    def pump(self, seconds=0.0):
        time.sleep(seconds)

    def call(self, *_args, timeout=0.0, **_fields):
        time.sleep(timeout)


# ---------------------------------------------------------------------------------------------

def main():
    if len(sys.argv) != 3:
        fail("usage: rtps_attack.py MODE SECONDS")
    mode, seconds = sys.argv[1], float(sys.argv[2])
    modes = ("datafrag_spdp", "datafrag_sedp", "datafrag_flood", "nackfrag_zero", "nackfrag_huge",
             "gap_huge", "gap_loop", "gap_skip", "heartbeat_huge", "soak", "none")
    if mode not in modes:
        fail(f"unknown mode {mode!r}: one of {', '.join(modes)}")
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    spdp_port = 7400 + 250 * domain
    listen = spdp_socket(spdp_port)  # before Cyclone starts: the node answers its SPDP at once
    # RTPS_ATTACK_OBSERVE=process: no Cyclone peer, only the node's process is watched (a node
    # under DDS Security talks to no unsecured peer; its test watches it with a trusted one).
    process_only = os.environ.get("RTPS_ATTACK_OBSERVE") == "process"
    if process_only and mode not in ("datafrag_spdp", "datafrag_sedp", "datafrag_flood", "none"):
        fail(f"mode {mode} needs a matched Cyclone endpoint: not with RTPS_ATTACK_OBSERVE=process")
    p = None if process_only else Peer(False)
    if p:
        p.service("get_simulation_state", bt.GetSimulationStateRequest,
                  bt.GetSimulationStateResponse)
    own_prefix = p.dp.get_guid().bytes[:12] if p else bytes(12)
    node_prefix, info = find_node(listen, own_prefix, p.pump if p else time.sleep, 30.0)
    listen.close()
    out = {"mode": mode, "domain": domain, "node_prefix": node_prefix.hex(),
           "own_prefix": own_prefix.hex(), "node_spdp": info}
    if p and not p.wait_for_node(20.0):
        fail("the node's rt/state or get_simulation_state never matched")

    matched = {}
    if mode.startswith("nackfrag") or mode == "soak":
        # Our Peer's reliable reader of rt/clock; the node's writer is reliable too.
        reader = p.clock
        writers = wait_until(lambda: of_node([reader.get_matched_publication_data(h)
                                              for h in reader.get_matched_publications()],
                                             node_prefix),
                             10.0, "no node writer of rt/clock matched", p.pump)
        wait_until(lambda: p.clocks, 10.0, "no rt/clock sample from the node", p.pump)
        matched = {"ours": reader.get_guid().bytes, "node": writers[0]}
    if mode.startswith(("gap", "heartbeat")) or mode == "soak":
        from cyclonedds.pub import DataWriter
        writer = DataWriter(p.dp, p.Topic(p.dp, "rt/disc_speed_cmd", bt.Float64, qos=p.qos),
                            qos=p.qos)
        readers = wait_until(lambda: of_node([writer.get_matched_subscription_data(h)
                                              for h in writer.get_matched_subscriptions()],
                                             node_prefix),
                             10.0, "no node reader of rt/disc_speed_cmd matched", p.pump)
        p.pump(1.5)  # the node's side of the match (our SEDP publication) settles
        matched.update(writer=writer.get_guid().bytes, node_reader=readers[0])
        matched.setdefault("ours", writer.get_guid().bytes)
        matched.setdefault("node", readers[0])
    if matched:
        out["our_endpoint"], out["node_endpoint"] = matched["ours"].hex(), matched["node"].hex()
    if p is None:
        p = Observer()
    p.pump(0.5)

    pid = int(os.environ["NODE_PID"]) if os.environ.get("NODE_PID") else None
    alive, rss = proc(pid) if pid else (None, None)
    out.update(rss_before_kb=rss, rss_max_kb=rss, alive_before=alive)

    meta = [(a if a != "0.0.0.0" else "127.0.0.1", port) for a, port in info["metatraffic"]][:1]
    user = [(a if a != "0.0.0.0" else "127.0.0.1", port) for a, port in info["default"]][:1]
    dgrams = []  # (bytes, destination)
    rand = lambda: os.urandom(12)  # noqa: E731
    if mode in ("datafrag_spdp", "datafrag_sedp"):
        r, w = (SPDP_R, SPDP_W) if mode == "datafrag_spdp" else (SEDP_PUB_R, SEDP_PUB_W)
        m = message(rand(), node_prefix, data_frag(r, w, 0xFFFFFFFF))
        dgrams += [(m, meta[0]), (m, (SPDP_GROUP, spdp_port))]
    elif mode == "datafrag_flood":
        dgrams += [(message(rand(), node_prefix, data_frag(SPDP_R, SPDP_W, 256 << 20)), meta[0])
                   for _ in range(20)]
    elif mode.startswith("nackfrag"):
        base, bits = (0, [0]) if mode == "nackfrag_zero" else (0xFFFFFF00, range(32))
        num_bits = 1 if mode == "nackfrag_zero" else 32
        for k in range(3):
            nf = nack_frag(matched["ours"][12:], matched["node"][12:], 1, base, num_bits, bits,
                           0x40000000 + k)
            dgrams.append((message(own_prefix, node_prefix, nf), user[0]))
    elif mode.startswith("gap"):
        starts = {"gap_huge": (5, 1), "gap_loop": (5,), "gap_skip": (1,)}[mode]
        for start in starts:
            g = gap(matched["node"][12:], matched["ours"][12:], start, 1 << 62)
            dgrams.append((message(own_prefix, node_prefix, g), user[0]))
    elif mode == "heartbeat_huge":
        hb = heartbeat(matched["node"][12:], matched["ours"][12:], 1, 1 << 62, 0x7FFF0000)
        dgrams.append((message(own_prefix, node_prefix, hb), user[0]))

    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    states_before = len(p.states)
    attack = time.time()
    for d, dest in dgrams:
        tx.sendto(d, dest)
        time.sleep(0.05)
    out["sent"] = len(dgrams)
    out["sent_to"] = sorted({f"{a}:{port}" for _, (a, port) in dgrams})
    soak = {"sent": 0, "stop": False}
    if mode == "soak":
        sender = threading.Thread(target=soak_sender, daemon=True,
                                  args=(soak, tx, node_prefix, own_prefix, matched, meta[0],
                                        user[0], seconds))
        sender.start()

    # The node's process, every 50 ms: RSS peak, the RSS each 0.5 s, the moment it died.
    watch = {"max": out["rss_max_kb"], "end": None, "died": None, "series": [], "stop": False}

    def watcher():
        last = -1.0
        while pid and not watch["stop"]:
            t = time.time() - attack
            live, kb = proc(pid)
            if live and kb is not None:
                watch["max"], watch["end"] = max(watch["max"] or 0, kb), kb
            if not live:
                watch["end"] = None
                if watch["died"] is None:
                    watch["died"] = t
            if t - last >= 0.5:
                watch["series"].append([round(t, 2), kb if live else None])
                last = t
            time.sleep(0.05)

    thread = threading.Thread(target=watcher, daemon=True)
    thread.start()
    # The user's view: states and service answers, in the whole window and its second half.
    calls = answered = answered_late = 0
    end, half = attack + seconds, attack + seconds / 2
    next_call, states_half = time.time(), None
    while time.time() < end:
        if states_half is None and time.time() >= half:
            states_half = len(p.states)
        if time.time() >= next_call:
            next_call += 0.5
            late = time.time() >= half
            r = p.call("get_simulation_state", timeout=0.45, structure_needs_at_least_one_member=0)
            calls += not process_only
            answered += r is not None
            answered_late += r is not None and late
        else:
            p.pump(0.02)
    watch["stop"] = True
    thread.join()
    soak["stop"] = True
    if mode == "soak":
        sender.join()
        out["sent"] = out["flood_sent"] = soak["sent"]
        out["rosout"] = []
    alive = proc(pid)[0] if pid else None
    out.update(states_before=states_before, states_after=len(p.states) - states_before,
               states_late=len(p.states) - (states_half or len(p.states)),
               calls=calls, answered=answered, answered_late=answered_late,
               rss_max_kb=watch["max"], rss_end_kb=watch["end"], alive=alive,
               died_after_s=watch["died"], rss_series=watch["series"])
    json.dump(clean(out), sys.stdout)
    print()


if __name__ == "__main__":
    main()
