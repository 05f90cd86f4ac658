#!/usr/bin/env python3
"""hostile_enip.py - an EtherNet/IP server that misbehaves, for the field tests.

Written apart from drl (standard library only, from the CIP and PCCC frame
layouts, with a toy drill of its own), so that drl's EtherNet/IP client is
judged against a peer that shares none of its code.  It serves the Logix tags
and the PCCC data files of `drl plc --proto enip` (docs/enip.md): Read Tag,
Write Tag and Multiple Service Packet, direct or inside Unconnected Send,
Execute PCCC with typed logical read, write and masked write, Identity.

The drill: feed pressure and rpm follow their set-points with first-order
lags (0.15 s and 0.4 s of plant time); rop follows a rock law, the feed
over the rock's strength in layers 0.4 ft thick; prot and rn follow from them,
with a little noise on prot.  Plant time is --speed times the wall clock, the
heartbeat counts plant periods of 10 ms.

Until --at seconds of wall time after its first client connected it is a
well-behaved PLC; from then on it misbehaves in the way --mode names:

  session   replies to SendRRData carry another session handle
  context   replies to SendRRData carry another sender context
  truncate  each SendRRData reply loses its last bytes; the connection stays open
  garbage   each SendRRData reply is replaced by as many random bytes
  stall     nothing more is answered (new connections are accepted, not answered)
  close     the connection is closed after each reply
  nan       the signal --sig reads NaN (the REAL tag and F8 file; its INT copy -1)
  freeze    the heartbeat stops (the values keep moving)
  service   CIP replies carry another service code
  type      REAL tags are answered with the type code of a DINT, others of a REAL
  status    tag reads are answered with general status 0x08 (service not supported)
  extra     each SendRRData reply is followed by a stray copy of itself
  tns       PCCC replies carry another transaction number (TNSW)
  count     Multiple Service Packet replies carry one reply fewer than asked
  expire    SendRRData is answered with encapsulation status 0x0064 (invalid
            session handle), then the connection closed: a PLC that forgot
            the session
  mutate    one to three random bytes of each SendRRData reply are changed
            (where a reply's checks may pass: values turn to garbage)
  route     Unconnected Send is refused (status 0x01, extended 0x0312: link
            address not valid), as by a chassis with no CPU in that slot

Every write it receives is appended to --writes as "t_wall,name,value".
It prints "listening PORT" when ready and stops by itself after --duration s.

With --read NAMES it reads those tags once and prints "NAME VALUE" lines;
with --observe it prints what a server started with --at 0 does to a read
(the mode it shows).  With --probe it is instead a small client that checks a server on --port
against the contract (the tag and file maps, the errors, the session rules):
a second independent peer for drl plc's server.  It exits 0 when all held.
"""
import argparse
import math
import os
import random
import socket
import struct
import sys
import threading
import time

# ---- frame layouts (all little-endian, as EtherNet/IP)
# encapsulation header: command, length, session handle, status, sender
# context (8 bytes), options
ENCAP = struct.Struct("<HHII8sI")
NOP, LIST_SERVICES, LIST_IDENTITY, LIST_INTERFACES = 0x00, 0x04, 0x63, 0x64
REGISTER, UNREGISTER, SEND_RR, SEND_UNIT = 0x65, 0x66, 0x6F, 0x70
# CIP elementary type codes
BOOL, SINT, INT, DINT, REAL = 0xC1, 0xC2, 0xC3, 0xC4, 0xCA
TFMT = {BOOL: "<B", SINT: "<b", INT: "<h", DINT: "<i", REAL: "<f"}
# PCCC file type codes
FT_B, FT_N, FT_F = 0x85, 0x89, 0x8A

SIGS = ["t", "depth", "feed", "rpm", "prot", "rop", "rn", "feed_sp", "rpm_sp"]
TAGS_REAL = ["T", "Depth", "Feed", "Rpm", "Prot", "Rop", "Rn", "FeedSpEcho",
             "RpmSpEcho"]


def i16(x):
    """a value as an INT image: rounded, clamped, NaN -1"""
    if isinstance(x, float) and math.isnan(x):
        return -1
    return max(-32768, min(32767, int(round(x))))


def wrap32(x):
    return ((x + 2 ** 31) % 2 ** 32) - 2 ** 31


def wrap16(x):
    return ((x + 2 ** 15) % 2 ** 16) - 2 ** 15


# ---- the drill
class Plant:
    def __init__(self, speed, mode, sig):
        self.speed, self.mode, self.sig = speed, mode, sig
        self.lock = threading.Lock()
        self.t0 = time.monotonic()
        self.t_last = 0.0
        self.feed = self.rpm = 0.0
        self.depth = 0.1
        self.rop = 0.0
        self.sp = {"feed": 0.0, "rpm": 0.0}
        self.enable = 0
        self.writes = 0
        self.rng = random.Random(7)
        self.beat_frozen = None
        self.faulty = lambda: False

    def ucs(self):
        # the rock law: strength in layers 0.4 ft thick
        return (12000.0, 18000.0, 9000.0, 22000.0)[int(self.depth / 0.4) % 4]

    def step(self):
        """the signals now (plant time), advanced exactly over the gap"""
        t = (time.monotonic() - self.t0) * self.speed
        dt = max(0.0, t - self.t_last)
        self.t_last = t
        fsp = min(max(self.sp["feed"], 0.0), 4600.0)
        rsp = min(max(self.sp["rpm"], 0.0), 140.0)
        self.feed += (fsp - self.feed) * (1 - math.exp(-dt / 0.15))
        self.rpm += (rsp - self.rpm) * (1 - math.exp(-dt / 0.4))
        u = self.ucs()
        self.rop = (0.06 * self.feed * (max(self.rpm, 0.0) / 120.0) ** 0.7 * 15000.0 / u
                    * (1 + self.rng.uniform(-0.003, 0.003)))
        self.depth += self.rop / 3600.0 * dt
        prot = (600.0 + 0.35 * self.feed * math.sqrt(u / 15000.0) + 3.0 * self.rpm
                + self.rng.uniform(-8.0, 8.0))
        rn = self.rop * 12.0 / 60.0 / self.rpm if self.rpm > 1 else 0.0
        v = {"t": t, "depth": self.depth, "feed": self.feed, "rpm": self.rpm,
             "prot": prot, "rop": self.rop, "rn": rn,
             "feed_sp": self.sp["feed"], "rpm_sp": self.sp["rpm"]}
        beat = int(t / 0.01)
        bad = self.faulty()
        if bad and self.mode == "nan":
            v[self.sig] = float("nan")
        if self.mode == "freeze":
            if not bad or self.beat_frozen is None:
                self.beat_frozen = beat
            beat = self.beat_frozen
        return v, beat

    def image(self):
        """every tag's (type, value), and the PCCC files, at this instant"""
        with self.lock:
            v, beat = self.step()
            tags = {n.lower(): (REAL, v[s]) for n, s in zip(TAGS_REAL, SIGS)}
            tags.update({
                "heartbeat": (DINT, wrap32(beat)),
                "status": (INT, 1 | (self.enable << 1)),
                "ready": (BOOL, 1),
                "feedpsi": (INT, i16(v["feed"])),
                "rpmx10": (INT, i16(10 * v["rpm"]) if not math.isnan(v["rpm"]) else -1),
                "writecount": (DINT, wrap32(self.writes)),
                "feedsp": (REAL, self.sp["feed"]),
                "rpmsp": (REAL, self.sp["rpm"]),
                "feedsppsi": (INT, i16(self.sp["feed"])),
                "rpmspx10": (INT, i16(10 * self.sp["rpm"])),
                "enable": (BOOL, self.enable),
            })
            f8 = [v[s] for s in SIGS] + [0.0] * 7
            f8[10], f8[11] = self.sp["feed"], self.sp["rpm"]

            def x(s, k):
                return -1 if math.isnan(v[s]) else i16(k * v[s])
            n7 = [wrap16(beat), 1 | (self.enable << 1), x("feed", 1), x("rpm", 10),
                  x("prot", 1), x("depth", 100), x("rop", 10), x("rn", 1000),
                  wrap16(self.writes), 0, i16(self.sp["feed"]), i16(10 * self.sp["rpm"]),
                  0, 0, 0, 0]
            b3 = [self.enable | 2, 0, 0, 0]
            return tags, {7: (FT_N, n7), 8: (FT_F, f8), 3: (FT_B, b3)}


WRITABLE = {"feedsp": REAL, "rpmsp": REAL, "feedsppsi": INT, "rpmspx10": INT,
            "enable": BOOL}


# ---- the server
class Server:
    def __init__(self, a):
        self.a = a
        self.plant = Plant(a.speed, a.mode, a.sig)
        self.plant.faulty = self.faulty
        self.t_conn = None
        self.rng = random.Random(11)
        self.wlog = open(a.writes, "a") if a.writes else None
        self.wlock = threading.Lock()

    def faulty(self):
        return self.t_conn is not None and time.monotonic() - self.t_conn >= self.a.at

    def log_write(self, name, value):
        if self.wlog:
            with self.wlock:
                self.wlog.write("%.4f,%s,%g\n" % (time.monotonic() - self.plant.t0, name, value))
                self.wlog.flush()

    # -- CIP
    @staticmethod
    def parse_path(p):
        """EPATH segments: a list of (kind, value)"""
        segs, i = [], 0
        while i < len(p):
            s = p[i]
            if s == 0x91:
                n = p[i + 1]
                segs.append(("sym", p[i + 2:i + 2 + n].decode("latin-1")))
                i += 2 + n + (n & 1)
            elif s in (0x20, 0x24, 0x30, 0x28):
                segs.append(({0x20: "class", 0x24: "inst", 0x30: "attr", 0x28: "elem"}[s], p[i + 1]))
                i += 2
            elif s in (0x21, 0x25, 0x31, 0x29):
                segs.append(({0x21: "class", 0x25: "inst", 0x31: "attr", 0x29: "elem"}[s],
                             struct.unpack_from("<H", p, i + 2)[0]))
                i += 4
            elif s == 0x2A:
                segs.append(("elem", struct.unpack_from("<I", p, i + 2)[0]))
                i += 6
            else:
                raise ValueError("segment 0x%02x" % s)
        return segs

    def reply(self, service, status=0, data=b"", ext=()):
        svc = service | 0x80
        if self.faulty() and self.a.mode == "service":
            svc = (service + 1) | 0x80
        return (bytes([svc, 0, status, len(ext)]) + b"".join(struct.pack("<H", e) for e in ext)
                + data)

    def cip(self, m, depth=0):
        """the reply to one CIP request m"""
        if len(m) < 2 or len(m) < 2 + 2 * m[1]:
            return bytes([0x80 | (m[0] if m else 0), 0, 0x13, 0])
        svc, words = m[0], m[1]
        try:
            path = self.parse_path(m[2:2 + 2 * words])
        except (ValueError, IndexError, struct.error):
            return self.reply(svc, 0x04)
        data = m[2 + 2 * words:]
        cls = dict((k, v) for k, v in path if k in ("class", "inst", "attr"))
        if svc == 0x52 and cls.get("class") == 6 and depth == 0:
            # Unconnected Send: tick, time-out ticks, the embedded request,
            # a pad to even, the route path (its size in words, reserved)
            n = struct.unpack_from("<H", data, 2)[0]
            inner = data[4:4 + n]
            rest = data[4 + n + (n & 1):]
            if len(inner) != n or len(rest) < 2 or len(rest) < 2 + 2 * rest[0]:
                return self.reply(svc, 0x13)
            if self.faulty() and self.a.mode == "route":
                return self.reply(svc, 0x01, b"\x00", ext=(0x0312,))
            return self.cip(inner, depth + 1)
        if svc == 0x0A and cls.get("class") == 2:
            cnt = struct.unpack_from("<H", data, 0)[0]
            offs = struct.unpack_from("<%dH" % cnt, data, 2)
            ends = list(offs[1:]) + [len(data)]
            rs = [self.cip(data[o:e], depth + 1) for o, e in zip(offs, ends)]
            if self.faulty() and self.a.mode == "count" and cnt > 1:
                cnt -= 1
                rs = rs[:cnt]
            off, head = 2 + 2 * cnt, []
            for r in rs:
                head.append(off)
                off += len(r)
            st = 0x1E if any(r[2] for r in rs) else 0
            return self.reply(svc, st, struct.pack("<H%dH" % cnt, cnt, *head) + b"".join(rs))
        if svc in (0x4C, 0x4D) and path and path[0][0] == "sym":
            return self.tag(svc, path, data)
        if svc == 0x4B and cls.get("class") == 0x67:
            return self.pccc(svc, data)
        if cls.get("class") == 1 and cls.get("inst") == 1 and svc in (0x01, 0x0E):
            ident = self.identity()
            if svc == 0x01:
                return self.reply(svc, 0, ident)
            attrs = {1: ident[0:2], 2: ident[2:4], 3: ident[4:6], 4: ident[6:8],
                     5: ident[8:10], 6: ident[10:14], 7: ident[14:]}
            a = cls.get("attr")
            return self.reply(svc, 0, attrs[a]) if a in attrs else self.reply(svc, 0x14)
        if cls.get("class") in (1, 2, 6, 0x67):
            return self.reply(svc, 0x08)
        return self.reply(svc, 0x05)

    @staticmethod
    def identity():
        name = b"hostile_enip"
        return (struct.pack("<HHHBBHI", 1, 0x0E, 0x2A, 1, 1, 0, 0x20202020)
                + bytes([len(name)]) + name)

    def tag(self, svc, path, data):
        name = path[0][1].lower()
        if len(path) > 1:
            return self.reply(svc, 0x04)  # no arrays here
        tags, _ = self.plant.image()
        if name not in tags:
            return self.reply(svc, 0x04)
        typ, val = tags[name]
        if svc == 0x4C:
            if len(data) < 2 or struct.unpack_from("<H", data)[0] != 1:
                return self.reply(svc, 0xFF, ext=(0x2105,))
            bad = self.faulty()
            if bad and self.a.mode == "status":
                return self.reply(svc, 0x08)
            code = typ
            if bad and self.a.mode == "type":
                code = DINT if typ == REAL else REAL
            return self.reply(svc, 0, struct.pack("<H", code) + struct.pack(TFMT[typ], val))
        # Write Tag: type, count, the value
        if len(data) < 4:
            return self.reply(svc, 0x13)
        wt, cnt = struct.unpack_from("<HH", data)
        if name not in WRITABLE:
            return self.reply(svc, 0x0F)
        if wt != WRITABLE[name]:
            return self.reply(svc, 0xFF, ext=(0x2107,))
        if cnt != 1 or len(data) < 4 + struct.calcsize(TFMT[wt]):
            return self.reply(svc, 0xFF, ext=(0x2105,))
        v = struct.unpack_from(TFMT[wt], data, 4)[0]
        self.set_point(name, v)
        return self.reply(svc)

    def set_point(self, name, v):
        p = self.plant
        with p.lock:
            p.writes += 1
            if name == "feedsp":
                p.sp["feed"] = v
            elif name == "rpmsp":
                p.sp["rpm"] = v
            elif name == "feedsppsi":
                p.sp["feed"] = float(v)
            elif name == "rpmspx10":
                p.sp["rpm"] = v / 10.0
            elif name == "enable":
                p.enable = 1 if v else 0
        self.log_write(name, v)

    # -- PCCC: requestor id (length, vendor, serial), CMD, STS, TNSW, FNC, ...
    def pccc(self, svc, data):
        n = data[0] if data else 0
        if n < 7 or len(data) < n + 5:
            return self.reply(svc, 0x13)
        rid, cmd, sts, tnsw, fnc = data[:n], data[n], data[n + 1], data[n + 2:n + 4], data[n + 4]
        body = data[n + 5:]
        head = rid + bytes([cmd | 0x40])

        if self.faulty() and self.a.mode == "tns":
            tnsw = struct.pack("<H", (struct.unpack("<H", tnsw)[0] + 1) & 0xFFFF)

        def out(st, payload=b""):
            return self.reply(svc, 0, head + bytes([st]) + tnsw + payload)
        if cmd == 0x06 and fnc == 0x00:   # echo
            return out(0, body)
        if cmd == 0x06 and fnc == 0x03:   # diagnostic status
            return out(0, bytes([0xEE, 0x31, 0x44]) + b"\0" * 21)
        if cmd != 0x0F or fnc not in (0xA2, 0xAA, 0xAB):
            return out(0x10)
        try:
            i, fields = 1, []
            size = body[0]
            for _ in range(4):   # file number, file type, element, sub-element
                if body[i] == 0xFF and len(fields) != 1:
                    fields.append(struct.unpack_from("<H", body, i + 1)[0])
                    i += 3
                else:
                    fields.append(body[i])
                    i += 1
        except (IndexError, struct.error):
            return out(0x10)
        fnum, ftype, elem, sub = fields
        _, files = self.plant.image()
        if fnum not in files or files[fnum][0] != ftype or sub != 0:
            return out(0x10)
        words = files[fnum][1]
        esz = 4 if ftype == FT_F else 2
        fmt = "<f" if ftype == FT_F else "<h"
        if size % esz or size == 0 or elem + size // esz > len(words):
            return out(0x10)
        k = size // esz
        if fnc == 0xA2:
            return out(0, b"".join(struct.pack(fmt, w) for w in words[elem:elem + k]))
        payload = body[i:]
        if fnc == 0xAB:
            if len(payload) < 2 * size:
                return out(0x10)
            mask, payload = payload[:size], payload[size:]
        elif len(payload) < size:
            return out(0x10)
        if fnc == 0xAB and ftype == FT_F:
            return out(0x10)   # a mask on a float
        for j in range(k):
            a = elem + j
            new = struct.unpack_from(fmt, payload, j * esz)[0]
            if fnc == 0xAB:
                m = struct.unpack_from("<H", mask, j * 2)[0]
                new = ((words[a] & 0xFFFF & ~m) | (new & 0xFFFF & m)) & 0xFFFF
                new = wrap16(new)
            key = (fnum, a)
            if key == (8, 10):
                self.set_point("feedsp", new)
            elif key == (8, 11):
                self.set_point("rpmsp", new)
            elif key == (7, 10):
                self.set_point("feedsppsi", new)
            elif key == (7, 11):
                self.set_point("rpmspx10", new)
            elif key == (3, 0):
                self.set_point("enable", new & 1)
            else:
                return out(0x10)   # a read-only element
        return out(0)

    # -- encapsulation
    def encap(self, c, st, hdr, body):
        """the reply frame to one request (None: no reply; 'close')"""
        cmd, _, sess, _, ctx, opt = hdr
        if cmd == NOP:
            return None
        if cmd == LIST_IDENTITY:
            sa = struct.pack(">hHI8x", 2, self.a.port, 0x7F000001)
            d = struct.pack("<H", 1) + sa + self.identity() + b"\x03"
            data = struct.pack("<HHH", 1, 0x0C, len(d)) + d
            return ENCAP.pack(cmd, len(data), 0, 0, ctx, 0) + data
        if cmd == LIST_SERVICES:
            d = struct.pack("<HH", 1, 0x0120) + b"Communications\0\0"
            data = struct.pack("<HHH", 1, 0x100, len(d)) + d
            return ENCAP.pack(cmd, len(data), 0, 0, ctx, 0) + data
        if cmd == LIST_INTERFACES:
            return ENCAP.pack(cmd, 2, 0, 0, ctx, 0) + b"\0\0"
        if cmd == REGISTER:
            if len(body) < 4 or struct.unpack_from("<H", body)[0] != 1 or st["sess"]:
                return ENCAP.pack(cmd, len(body), 0, 0x69, ctx, 0) + body
            st["sess"] = self.rng.randrange(1, 2 ** 32)
            return ENCAP.pack(cmd, 4, st["sess"], 0, ctx, 0) + struct.pack("<HH", 1, 0)
        if cmd == UNREGISTER:
            return "close"
        if cmd != SEND_RR:
            return ENCAP.pack(cmd, 0, sess, 0x01, ctx, 0)
        if not st["sess"] or sess != st["sess"] or (self.faulty() and self.a.mode == "expire"):
            st["close"] = True
            return ENCAP.pack(cmd, 0, sess, 0x64, ctx, 0)
        # interface handle, time-out, CPF: item count, items (type, length)
        try:
            n = struct.unpack_from("<H", body, 6)[0]
            i, msg = 8, None
            for _ in range(n):
                typ, ln = struct.unpack_from("<HH", body, i)
                if typ == 0xB2:
                    msg = body[i + 4:i + 4 + ln]
                i += 4 + ln
        except struct.error:
            msg = None
        if msg is None:
            return ENCAP.pack(cmd, 0, sess, 0x03, ctx, 0)
        r = self.cip(msg)
        data = struct.pack("<IHHHHHH", 0, 0, 2, 0, 0, 0xB2, len(r)) + r
        bad = self.faulty()
        if bad and self.a.mode == "session":
            sess = (sess ^ 0x5A5A0001) or 1
        if bad and self.a.mode == "context":
            ctx = bytes([ctx[0] ^ 0xFF]) + ctx[1:]
        frame = ENCAP.pack(cmd, len(data), sess, 0, ctx, opt) + data
        if bad and self.a.mode == "garbage":
            frame = bytes(self.rng.randrange(256) for _ in frame)
        if bad and self.a.mode == "mutate":
            frame = bytearray(frame)
            for _ in range(self.rng.randint(1, 3)):
                frame[self.rng.randrange(len(frame))] = self.rng.randrange(256)
            frame = bytes(frame)
        if bad and self.a.mode == "truncate":
            frame = frame[:len(frame) - 3]
        return frame

    def serve(self, c):
        c.settimeout(self.a.duration)
        st = {"sess": 0, "close": False}
        try:
            while True:
                h = recv_n(c, ENCAP.size)
                hdr = ENCAP.unpack(h)
                if hdr[1] > 4096:
                    return
                body = recv_n(c, hdr[1])
                if self.faulty() and self.a.mode == "stall":
                    continue
                r = self.encap(c, st, hdr, body)
                if r == "close":
                    return
                if r is not None:
                    # (a stray copy in the same write: there before the next request)
                    if (self.faulty() and self.a.mode == "extra" and hdr[0] == SEND_RR
                            and not st["close"]):
                        r += r
                    c.sendall(r)
                if st["close"] or (self.faulty() and self.a.mode == "close"):
                    return
        except (ConnectionError, OSError, socket.timeout):
            pass
        finally:
            c.close()

    def run(self):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", self.a.port))
        s.listen(16)
        s.settimeout(0.2)
        print("listening %d" % self.a.port, flush=True)
        conns = 0
        end = time.monotonic() + self.a.duration
        while time.monotonic() < end and conns < 10000:
            try:
                c, _ = s.accept()
            except socket.timeout:
                continue
            conns += 1
            if self.t_conn is None:
                self.t_conn = time.monotonic()
            c.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            threading.Thread(target=self.serve, args=(c,), daemon=True).start()
        s.close()


def recv_n(c, n):
    b = b""
    while len(b) < n:
        k = c.recv(n - len(b))
        if not k:
            raise ConnectionError("closed")
        b += k
    return b


# ---- the probe: a client of its own, checking a server against the contract
class Client:
    def __init__(self, port, slot):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=2)
        self.slot = slot
        self.ctx = 0
        h = self.request(REGISTER, struct.pack("<HH", 1, 0), sess=0)
        assert h[3] == 0 and h[2] != 0, ("RegisterSession", h)
        self.sess = h[2]

    def request(self, cmd, data, sess=None):
        self.ctx += 1
        ctx = struct.pack("<Q", 0xC0FFEE00 + self.ctx)
        sess = self.sess if sess is None else sess
        self.s.sendall(ENCAP.pack(cmd, len(data), sess, 0, ctx, 0) + data)
        h = ENCAP.unpack(recv_n(self.s, ENCAP.size))
        self.body = recv_n(self.s, h[1])
        assert h[0] == cmd and h[4] == ctx, ("reply header", h, ctx)
        return h

    def cip(self, msg):
        svc = msg[0]
        if self.slot is not None:
            route = bytes([1, self.slot])
            msg = (bytes([0x52, 2, 0x20, 0x06, 0x24, 0x01, 0x0A, 0x0E])
                   + struct.pack("<H", len(msg)) + msg + b"\0" * (len(msg) & 1)
                   + bytes([len(route) // 2, 0]) + route)
        cpf = struct.pack("<IHHHHHH", 0, 5, 2, 0, 0, 0xB2, len(msg)) + msg
        h = self.request(SEND_RR, cpf)
        assert h[3] == 0, ("SendRRData status", hex(h[3]))
        b = self.body
        n, t0, l0, t1, l1 = struct.unpack_from("<HHHHH", b, 6)
        assert (n, t0, l0, t1) == (2, 0, 0, 0xB2), ("CPF", n, t0, l0, t1)
        r = b[16:16 + l1]
        assert len(r) == l1 and len(r) >= 4, ("reply length", l1, r)
        assert r[0] == svc | 0x80, ("reply service", hex(svc), r[:4])
        return r

    @staticmethod
    def sym(name):
        n = name.encode()
        p = bytes([0x91, len(n)]) + n + b"\0" * (len(n) & 1)
        return bytes([len(p) // 2]) + p

    def read_tags(self, names):
        reqs = [bytes([0x4C]) + self.sym(n) + struct.pack("<H", 1) for n in names]
        offs, o = [], 2 + 2 * len(reqs)
        for q in reqs:
            offs.append(o)
            o += len(q)
        msp = (bytes([0x0A, 2, 0x20, 0x02, 0x24, 0x01])
               + struct.pack("<H%dH" % len(reqs), len(reqs), *offs) + b"".join(reqs))
        r = self.cip(msp)
        assert r[0] == 0x8A and r[2] in (0, 0x1E), ("MSP reply", r[:4])
        d = r[4 + 2 * r[3]:]
        cnt = struct.unpack_from("<H", d)[0]
        assert cnt == len(names), cnt
        offs = struct.unpack_from("<%dH" % cnt, d, 2)
        out = []
        for o, e in zip(offs, list(offs[1:]) + [len(d)]):
            x = d[o:e]
            assert x[0] == 0xCC, ("read reply", x[:4])
            if x[2]:
                out.append(("err", x[2]))
                continue
            typ = struct.unpack_from("<H", x, 4)[0]
            out.append((typ, struct.unpack_from(TFMT[typ], x, 6)[0]))
        return out

    def write_tag(self, name, typ, v):
        r = self.cip(bytes([0x4D]) + self.sym(name) + struct.pack("<HH", typ, 1)
                     + struct.pack(TFMT[typ], v))
        assert r[0] == 0xCD, r[:4]
        return r[2], (struct.unpack_from("<H", r, 4)[0] if r[3] else None)

    def pccc(self, fnc, size, fnum, ftype, elem, extra=b""):
        msg = (bytes([0x4B, 2, 0x20, 0x67, 0x24, 0x01, 7]) + struct.pack("<HI", 0x1234, 0x5678)
               + bytes([0x0F, 0]) + struct.pack("<H", 0x4242 + fnum) + bytes([fnc, size, fnum, ftype, elem, 0])
               + extra)
        r = self.cip(msg)
        assert r[0] == 0xCB and r[2] == 0, r[:8]
        p = r[4 + 2 * r[3]:]
        assert p[:7] == msg[6:13] and p[7] == 0x4F, ("PCCC reply head", p[:12])
        assert p[9:11] == struct.pack("<H", 0x4242 + fnum), "TNSW"
        return p[8], p[11:]


def probe(a):
    """check a server on --port: reads, writes, errors, session rules"""
    ok = []

    def check(what, cond, *info):
        if not cond:
            print("probe: FAIL: %s %s" % (what, info), flush=True)
        ok.append(bool(cond))
    c = Client(a.port, a.slot)
    names = TAGS_REAL + ["Heartbeat", "Status", "Ready", "FeedPsi", "RpmX10", "WriteCount"]
    v1 = c.read_tags(names)
    time.sleep(0.2)
    v = c.read_tags(names)
    d = dict(zip(names, v))
    check("types", all(v[i][0] == REAL for i in range(9)) and d["Heartbeat"][0] == DINT
          and d["Status"][0] == INT and d["Ready"][0] == BOOL and d["WriteCount"][0] == DINT,
          v)
    check("time moves", v[0][1] > v1[0][1] > 0, v1[0], v[0])
    check("heartbeat moves", d["Heartbeat"][1] != dict(zip(names, v1))["Heartbeat"][1], d["Heartbeat"])
    check("ready", d["Ready"][1] != 0 and d["Status"][1] & 1, d["Ready"], d["Status"])
    check("depth", 0 < d["Depth"][1] < 1000, d["Depth"])
    check("FeedPsi", abs(d["FeedPsi"][1] - d["Feed"][1]) <= 1 + 0.05 * abs(d["Feed"][1]), d["FeedPsi"], d["Feed"])
    check("names case-insensitive", c.read_tags(["hEaRtBeAt"])[0][0] == DINT)
    check("unknown tag", c.read_tags(["NoSuchTag"])[0] in (("err", 4), ("err", 5)))
    w0 = d["WriteCount"][1]
    check("write FeedSp", c.write_tag("FeedSp", REAL, 1234.5) == (0, None))
    check("write RpmSpX10", c.write_tag("RpmSpX10", INT, 1100) == (0, None))
    check("write Enable", c.write_tag("Enable", BOOL, 1) == (0, None))
    st, ext = c.write_tag("FeedSp", DINT, 5)
    check("type mismatch", (st, ext) == (0xFF, 0x2107), hex(st), ext)
    st, _ = c.write_tag("Feed", REAL, 5.0)
    check("read-only tag refused", st != 0, hex(st))
    time.sleep(0.05)
    e = dict(zip(["FeedSp", "RpmSp", "FeedSpEcho", "RpmSpEcho", "Enable", "Status", "WriteCount"],
                 c.read_tags(["FeedSp", "RpmSp", "FeedSpEcho", "RpmSpEcho", "Enable", "Status",
                              "WriteCount"])))
    check("set-points read back", abs(e["FeedSp"][1] - 1234.5) < 1e-3 and abs(e["RpmSp"][1] - 110) < 1e-3, e)
    check("set-points echoed", abs(e["FeedSpEcho"][1] - 1234.5) < 1e-3 and abs(e["RpmSpEcho"][1] - 110) < 1e-3, e)
    check("enable in status", e["Enable"][1] != 0 and e["Status"][1] & 2, e)
    check("write count", (e["WriteCount"][1] - w0) % 2 ** 32 >= 3, w0, e["WriteCount"])
    # PCCC
    sts, f = c.pccc(0xA2, 36, 8, FT_F, 0)
    fv = struct.unpack("<9f", f) if sts == 0 and len(f) == 36 else None
    check("F8:0..8", fv is not None and fv[0] > 0 and abs(fv[7] - 1234.5) < 1e-3, sts, f)
    sts, n = c.pccc(0xA2, 18, 7, FT_N, 0)
    nv = struct.unpack("<9h", n) if sts == 0 and len(n) == 18 else None
    check("N7:0..8", nv is not None and nv[1] & 3 == 3, sts, n)
    sts, _ = c.pccc(0xAA, 4, 8, FT_F, 10, struct.pack("<f", 2345.0))
    check("F8:10 write", sts == 0, sts)
    sts, _ = c.pccc(0xAA, 2, 7, FT_N, 11, struct.pack("<h", 1200))
    check("N7:11 write", sts == 0, sts)
    sts, _ = c.pccc(0xAB, 2, 3, FT_B, 0, struct.pack("<HH", 1, 0))
    check("B3:0/0 masked write", sts == 0, sts)
    time.sleep(0.05)
    sts, f = c.pccc(0xA2, 8, 8, FT_F, 10)
    check("F8:10, F8:11 read back", sts == 0 and struct.unpack("<2f", f) == (2345.0, 120.0), sts, f)
    sts, b = c.pccc(0xA2, 2, 3, FT_B, 0)
    check("B3:0 enable off, ready on", sts == 0 and struct.unpack("<H", b)[0] & 3 == 2, sts, b)
    sts, _ = c.pccc(0xA2, 2, 9, FT_N, 0)
    check("unknown file", sts == 0x10, sts)
    sts, _ = c.pccc(0xA2, 4, 7, FT_N, 15)
    check("beyond N7", sts == 0x10, sts)
    # a wrong session handle: status 0x64, then closed
    c.s.sendall(ENCAP.pack(SEND_RR, 0, c.sess ^ 1, 0, b"x" * 8, 0))
    h = ENCAP.unpack(recv_n(c.s, ENCAP.size))
    check("wrong session: 0x64", h[3] == 0x64, h)
    recv_n(c.s, h[1])
    try:
        c.s.settimeout(2)
        closed = c.s.recv(1) == b""
    except OSError:
        closed = True
    check("wrong session: closed", closed)
    c.s.close()
    c = Client(a.port, a.slot)
    h = c.request(LIST_IDENTITY, b"", sess=0)
    check("ListIdentity", h[3] == 0 and struct.unpack_from("<HH", c.body) == (1, 0x0C), h)
    c.write_tag("Enable", BOOL, 0)
    c.s.sendall(ENCAP.pack(UNREGISTER, 0, c.sess, 0, b"\0" * 8, 0))
    try:
        c.s.settimeout(2)
        closed = c.s.recv(1) == b""
    except OSError:
        closed = True
    check("UnRegisterSession: closed", closed)
    c.s.close()
    print("probe: %d of %d checks held" % (sum(ok), len(ok)), flush=True)
    return 0 if all(ok) else 1


def observe(a):
    """what a server started with --mode M --at 0 does to a few requests
    (printed as one word, the mode it shows, for the suite's self-check)"""
    s = socket.create_connection(("127.0.0.1", a.port), timeout=0.5)
    s.sendall(ENCAP.pack(REGISTER, 4, 0, 0, b"register", 0) + struct.pack("<HH", 1, 0))
    try:
        h = ENCAP.unpack(recv_n(s, ENCAP.size))
    except socket.timeout:
        return "stall"
    recv_n(s, h[1])
    sess, k = h[2], [0]

    def rr(msg, svc=None):
        """one SendRRData: the CIP reply (to service svc, else msg's), or
        what went wrong"""
        k[0] += 1
        cpf = struct.pack("<IHHHHHH", 0, 5, 2, 0, 0, 0xB2, len(msg)) + msg
        ctx = b"ctx%05d" % k[0]
        s.sendall(ENCAP.pack(SEND_RR, len(cpf), sess, 0, ctx, 0) + cpf)
        try:
            h = ENCAP.unpack(recv_n(s, ENCAP.size))
        except socket.timeout:
            return "stall"
        except ConnectionError:
            return "close"
        if h[0] != SEND_RR or h[1] > 4096:
            return "garbage"
        if h[3] == 0x64:
            return "expire"
        if h[2] != sess:
            return "session"
        if h[4] != ctx:
            return "context"
        try:
            b = recv_n(s, h[1])
        except socket.timeout:
            return "truncate"
        s.settimeout(0.05)
        try:
            more = s.recv(1, socket.MSG_PEEK)
        except socket.timeout:
            more = b""
        s.settimeout(0.5)
        if more:
            return "extra"
        r = b[16:]
        return r if r[0] == (msg[0] if svc is None else svc) | 0x80 else "service"

    def beat():
        r = rr(bytes([0x4C]) + Client.sym("Heartbeat") + struct.pack("<H", 1))
        if isinstance(r, str):
            return r
        if r[2]:
            return "status"
        if struct.unpack_from("<H", r, 4)[0] != DINT:
            return "type"
        return struct.unpack_from("<i", r, 6)[0]
    b0 = beat()
    if isinstance(b0, str):
        return b0
    q = bytes([0x4C]) + Client.sym("T") + struct.pack("<H", 1)
    r = rr(bytes([0x52, 2, 0x20, 0x06, 0x24, 0x01, 0x0A, 0x0E]) + struct.pack("<H", len(q)) + q
           + b"\0" * (len(q) & 1) + bytes([1, 0, 1, 0]), 0x4C)
    if isinstance(r, str) or r[2]:
        return "route"
    r = rr(bytes([0x0A, 2, 0x20, 0x02, 0x24, 0x01]) + struct.pack("<HHH", 2, 6, 6 + len(q)) + q + q)
    if isinstance(r, str) or struct.unpack_from("<H", r, 4)[0] != 2:
        return "count"
    r = rr(bytes([0x4B, 2, 0x20, 0x67, 0x24, 0x01, 7]) + struct.pack("<HI", 1, 2)
           + bytes([0x0F, 0]) + struct.pack("<H", 4321) + bytes([0xA2, 2, 7, FT_N, 0, 0]))
    if isinstance(r, str) or r[13:15] != struct.pack("<H", 4321):
        return "tns"
    time.sleep(0.1)
    return "freeze" if beat() == b0 else "good"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--mode", default="good")
    ap.add_argument("--sig", default="prot", choices=SIGS[1:7])
    ap.add_argument("--at", type=float, default=1e9)
    ap.add_argument("--speed", type=float, default=5.0)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--writes", default=None)
    ap.add_argument("--probe", action="store_true")
    ap.add_argument("--read", default=None,
                    help="read these tags (comma-separated) from --port and print them")
    ap.add_argument("--observe", action="store_true",
                    help="print what the server on --port does to a read")
    ap.add_argument("--slot", type=int, default=0, help="probe: route slot (-1: direct)")
    a = ap.parse_args()
    if a.read:
        a.slot = None if a.slot < 0 else a.slot
        names = a.read.split(",")
        c = Client(a.port, a.slot)
        for n, (typ, v) in zip(names, c.read_tags(names)):
            print("%s %s" % (n, v))
        c.s.close()
        return 0
    if a.observe:
        a.slot = None
        print(observe(a))
        return 0
    if a.probe:
        a.slot = None if a.slot < 0 else a.slot
        try:
            return probe(a)
        except (AssertionError, OSError, struct.error, ConnectionError) as e:
            print("probe: FAIL: %r" % (e,), flush=True)
            return 1
    Server(a).run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
