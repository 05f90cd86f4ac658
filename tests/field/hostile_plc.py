#!/usr/bin/env python3
"""hostile_plc.py - a Modbus TCP server that misbehaves, for the field tests.

Written apart from drl (raw sockets, its own framing and its own toy drill),
so that drl's client is judged against a peer that shares none of its code.
Until --at seconds of wall time after its first client connected (so that
a client slow to start on a loaded machine still sees the good part) it is
a well-behaved PLC with the register
map of `drl plc` (input registers: float32 ABCD t 0, depth 2, feed 4, rpm 6,
prot 8, rop 10, rn 12, heartbeat uint16 18; discrete input 0 ready; holding
registers 0 feed and 2 rpm set-points, float32; coil 0 enable); from then on
it misbehaves in the way --mode names:

  unit       replies carry another unit id
  proto      replies carry protocol id 1
  tid        replies carry another transaction id
  drip       each reply is sent a byte at a time, --drip seconds apart
  truncate   each reply loses its last bytes; the connection stays open
  exception  every read is answered with exception 4 (device failure)
  freeze     the heartbeat and every value stop where they are
  close      the connection is closed after each answer
  denormal   depth, prot and rn read subnormal floats (1e-40), frozen
  nanrpm     rpm reads NaN
  length     replies claim a length of 2000 bytes
  extra      each reply is followed by a stray copy of itself
  blip       prot reads 9000 psi for 0.1 s, then every value stays where it
             was (the heartbeat too)
  refuse     every write is answered with exception 4 (device failure); the
             reads stay good

Every write it receives is appended to --writes as "t_wall,addr,value" (the
value decoded as float32 for holding registers, 0/1 for the coil), so a test
can read what the controller commanded.  It prints "listening PORT" when
ready and stops by itself after --duration seconds.
"""
import argparse
import math
import random
import socket
import struct
import sys
import threading
import time

ap = argparse.ArgumentParser()
ap.add_argument("--port", type=int, required=True)
ap.add_argument("--mode", default="good")
ap.add_argument("--at", type=float, default=1e9)
ap.add_argument("--drip", type=float, default=0.004)
ap.add_argument("--speed", type=float, default=5.0)
ap.add_argument("--duration", type=float, default=60.0)
ap.add_argument("--writes", default=None)
args = ap.parse_args()

T0 = time.monotonic()
T_CONN = [None]  # when the first client connected: the faults count from it
lock = threading.Lock()
state = {"feed_sp": 0.0, "rpm_sp": 0.0, "enable": 0, "beat": 0,
         "depth": 0.1, "t_last": 0.0, "frozen": None}
rng = random.Random(7)
wlog = open(args.writes, "a") if args.writes else None


def wall():
    return time.monotonic() - T0


def since_conn():
    return -1.0 if T_CONN[0] is None else time.monotonic() - T_CONN[0]


def faulty():
    return since_conn() >= args.at


def plant():
    """A toy drill: prot and rop follow the feed set-point, with noise."""
    with lock:
        t = wall() * args.speed
        dt = max(0.0, t - state["t_last"])
        state["t_last"] = t
        feed = min(max(state["feed_sp"], 0.0), 4600.0)
        rpm = min(max(state["rpm_sp"], 0.0), 140.0)
        rop = 0.05 * feed + rng.uniform(-0.5, 0.5)
        state["depth"] += max(rop, 0.0) / 3600.0 * dt
        prot = 800.0 + 0.5 * feed + rng.uniform(-5, 5)
        rn = rop * 12.0 / 60.0 / rpm if rpm > 1 else 0.0
        state["beat"] = (state["beat"] + 1) & 0xFFFF
        vals = {0: t, 2: state["depth"], 4: feed, 6: rpm, 8: prot, 10: rop,
                12: rn}
        if args.mode == "blip" and args.at <= since_conn() < args.at + 0.1:
            vals[8] = 9000.0
        elif args.mode in ("freeze", "denormal", "blip") and faulty():
            if state["frozen"] is None:
                state["frozen"] = (dict(vals), state["beat"])
            vals, beat = dict(state["frozen"][0]), state["frozen"][1]
            if args.mode == "denormal":
                for a in (2, 8, 12):
                    vals[a] = 1e-40
            if args.mode in ("freeze", "blip"):
                state["beat"] = beat
        if args.mode == "nanrpm" and faulty():
            vals[6] = float("nan")
        return vals, state["beat"]


def input_regs():
    vals, beat = plant()
    regs = [0] * 27
    for a, v in vals.items():
        hi, lo = struct.unpack(">HH", struct.pack(">f", v))
        regs[a], regs[a + 1] = hi, lo
    regs[18] = beat
    regs[19] = 1 | (state["enable"] << 1)
    return regs


def log_write(addr, value):
    if wlog:
        wlog.write("%.4f,%d,%g\n" % (wall(), addr, value))
        wlog.flush()


def answer(fc, body):
    """The reply PDU to one request PDU (function code fc, data body)."""
    if fc in (5, 6, 16) and args.mode == "refuse" and faulty():
        return bytes([fc | 0x80, 4])
    if fc in (3, 4, 1, 2):
        addr, n = struct.unpack(">HH", body[:4])
        if args.mode == "exception" and faulty():
            return bytes([fc | 0x80, 4])
        if fc == 4:
            regs = input_regs()
        elif fc == 3:
            with lock:
                regs = list(struct.unpack(">HHHH", struct.pack(
                    ">ff", state["feed_sp"], state["rpm_sp"])))
        else:
            regs = [1] if fc == 2 else [state["enable"]]
        if addr + n > len(regs):
            return bytes([fc | 0x80, 2])
        if fc in (1, 2):
            bits = regs[addr:addr + n]
            out = bytearray((n + 7) // 8)
            for i, b in enumerate(bits):
                out[i // 8] |= (b & 1) << (i % 8)
            return bytes([fc, len(out)]) + bytes(out)
        data = b"".join(struct.pack(">H", r) for r in regs[addr:addr + n])
        return bytes([fc, len(data)]) + data
    if fc == 5:
        addr, v = struct.unpack(">HH", body[:4])
        with lock:
            state["enable"] = 1 if v == 0xFF00 else 0
        log_write(100000 + addr, state["enable"])
        return bytes([fc]) + body[:4]
    if fc == 6:
        return bytes([fc]) + body[:4]
    if fc == 16:
        addr, n, nb = struct.unpack(">HHB", body[:5])
        words = struct.unpack(">%dH" % n, body[5:5 + 2 * n])
        if n == 2:
            v = struct.unpack(">f", struct.pack(">HH", *words))[0]
            with lock:
                if addr == 0:
                    state["feed_sp"] = v
                elif addr == 2:
                    state["rpm_sp"] = v
            log_write(addr, v)
        return bytes([fc]) + body[:4]
    return bytes([fc | 0x80, 1])


def recv_n(c, n):
    b = b""
    while len(b) < n:
        k = c.recv(n - len(b))
        if not k:
            raise ConnectionError
        b += k
    return b


def serve(c):
    c.settimeout(args.duration)
    try:
        while wall() < args.duration:
            h = recv_n(c, 7)
            tid, proto, length, unit = struct.unpack(">HHHB", h)
            if length < 2 or length > 254:
                return
            pdu = recv_n(c, length - 1)
            rsp = answer(pdu[0], pdu[1:])
            bad = faulty()
            if bad and args.mode == "unit":
                unit = (unit + 1) & 0xFF
            if bad and args.mode == "proto":
                proto = 1
            if bad and args.mode == "tid":
                tid = (tid + 7) & 0xFFFF
            ln = len(rsp) + 1
            if bad and args.mode == "length":
                ln = 2000
            frame = struct.pack(">HHHB", tid, proto, ln, unit) + rsp
            if bad and args.mode == "truncate":
                c.sendall(frame[:len(frame) - 2])
                continue
            if bad and args.mode == "drip":
                for i in range(len(frame)):
                    c.sendall(frame[i:i + 1])
                    time.sleep(args.drip)
                continue
            c.sendall(frame)
            if bad and args.mode == "extra":
                c.sendall(frame)
            if bad and args.mode == "close":
                return
    except (ConnectionError, OSError, socket.timeout):
        pass
    finally:
        c.close()


def main():
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", args.port))
    s.listen(16)
    s.settimeout(0.2)
    print("listening %d" % args.port, flush=True)
    conns = 0
    while wall() < args.duration and conns < 10000:
        try:
            c, _ = s.accept()
        except socket.timeout:
            continue
        conns += 1
        if T_CONN[0] is None:
            T_CONN[0] = time.monotonic()
        c.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        threading.Thread(target=serve, args=(c,), daemon=True).start()
    s.close()


if __name__ == "__main__":
    main()
