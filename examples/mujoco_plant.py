#!/usr/bin/env python3
"""A plant independent of fuzzytrack: a MuJoCo model of the paper's arm served over UDP with
the protocol of docs/protocol.md, for `fuzzytrack control --rig udp://HOST:PORT`.

The model is robots/paper-2link.xml (Table 2's masses, lengths, centres of mass and inertias;
torque motors; RK4). Each command is held as the joints' torque over one control period of
`--substeps` RK4 steps. Standard library sockets, struct and hmac only, besides `mujoco`.

    python examples/mujoco_plant.py --listen 127.0.0.1:7700 [--lockstep | --realtime]
        [--period 0.001] [--substeps 4] [--q0-deg 10 -10] [--key-file FILE] [--once]

`--lockstep` (the default) advances one period per command, so that the run does not depend on
time; `--realtime` keeps the plant's own clock and latches zero torque with the WATCHDOG fault
after `--watchdog` periods without a command. Any address but loopback needs a shared key
(`--key-file` or FUZZYTRACK_KEY); every packet then carries an HMAC-SHA256 tag.
"""

from __future__ import annotations

import argparse
import hashlib
import hmac
import ipaddress
import math
import os
import pathlib
import secrets
import select
import socket
import struct
import sys
import time

VERSION = 1
STATE_MAGIC, COMMAND_MAGIC = b"FTst", b"FTcm"
STATE_HEAD = struct.Struct("<4sHHQQQIIfIQ")  # 56 bytes
COMMAND_HEAD = struct.Struct("<4sHHQQII")  # 32 bytes
TAG = 32
FAULT, HOLDING, TRUTH, LOCKSTEP, STOPPED = 1, 2, 4, 8, 16
WATCHDOG = 1
HELLO, STOP = 1, 2
ROOT = pathlib.Path(__file__).resolve().parents[1]


class Link:
    """Packets of `n` joints, tagged with `key` if there is one."""

    def __init__(self, n: int, key: bytes | None):
        self.n, self.key = n, key
        self.joint = struct.Struct(f"<{7 * n}d")
        self.command_values = struct.Struct(f"<{n}d")
        self.command_len = COMMAND_HEAD.size + 8 * n + (TAG if key else 0)

    def seal(self, body: bytes) -> bytes:
        if self.key is None:
            return body
        return body + hmac.new(self.key, body, hashlib.sha256).digest()

    def state(self, session, hello, seq, time_ns, status, fault, rate, rtt, joints) -> bytes:
        head = STATE_HEAD.pack(STATE_MAGIC, VERSION, self.n, session, seq, time_ns, status,
                               fault, rate, rtt, hello)
        return self.seal(head + self.joint.pack(*joints))

    def command(self, packet: bytes):
        """(session, seq, flags, values), or None for a packet to drop."""
        if len(packet) != self.command_len:
            return None
        if self.key is not None:
            body, tag = packet[:-TAG], packet[-TAG:]
            if not hmac.compare_digest(hmac.new(self.key, body, hashlib.sha256).digest(), tag):
                return None
        else:
            body = packet
        magic, version, n, session, seq, flags, _ = COMMAND_HEAD.unpack_from(body)
        if magic != COMMAND_MAGIC or version != VERSION or n != self.n:
            return None
        u = self.command_values.unpack_from(body, COMMAND_HEAD.size)
        return session, seq, flags, u


class Arm:
    """The MuJoCo model, a control period at a time."""

    def __init__(self, model_path: pathlib.Path, period: float, substeps: int, q0, qd0):
        import mujoco  # only the plant needs it

        self.mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_path(str(model_path))
        self.model.opt.timestep = period / substeps
        self.model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        self.substeps = substeps
        self.q0, self.qd0 = q0, qd0
        self.n = self.model.nu
        self.reset()

    def reset(self):
        self.data = self.mujoco.MjData(self.model)
        self.data.qpos[:] = self.q0
        self.data.qvel[:] = self.qd0
        self.mujoco.mj_forward(self.model, self.data)
        self.applied = [math.nan] * self.n

    def step(self, u):
        self.data.ctrl[:] = u
        for _ in range(self.substeps):
            self.mujoco.mj_step(self.model, self.data)
        self.applied = list(u)

    def joints(self):
        """Per joint: q_meas, qd_est, q, qd (exact sensors), dac, drive, current."""
        out = []
        for i in range(self.n):
            q, qd, a = float(self.data.qpos[i]), float(self.data.qvel[i]), self.applied[i]
            out += [q, qd, q, qd, a, a, 0.0 if not math.isnan(a) else math.nan]
        return out


def serve_session(sock, link: Link, arm: Arm, args, peer, hello) -> str:
    arm.reset()
    session = secrets.randbits(64) or 1
    lockstep = not args.realtime
    k, u, latched, misses, held = 0, [0.0] * link.n, 0, 0, False
    recent = [True] * 100
    rtt, sent_at = 0xFFFFFFFF, 0.0

    def send():
        nonlocal sent_at
        status = TRUTH | (LOCKSTEP if lockstep else 0) | (HOLDING if held else 0)
        status |= FAULT if latched else 0
        rate = sum(recent) / len(recent)
        sock.sendto(link.state(session, hello, k, round(k * args.period * 1e9), status, latched,
                               rate, rtt, arm.joints()), peer)
        sent_at = time.perf_counter()

    def receive(until: float):
        """'current' (command for k in u_next), 'repeat', 'stop' or None at `until`."""
        nonlocal rtt
        while True:
            left = until - time.perf_counter()
            if left <= 0 or not select.select([sock], [], [], left)[0]:
                return None, None
            packet, sender = sock.recvfrom(2048)
            if sender != peer:
                continue
            c = link.command(packet)
            if c is None or c[0] != session:
                continue
            _, seq, flags, values = c
            if flags & STOP:
                return "stop", values
            if seq == k and all(math.isfinite(v) for v in values):
                rtt = min(int((time.perf_counter() - sent_at) * 1e9), 0xFFFFFFFE)
                return "current", values
            if k > 0 and seq == k - 1:
                return "repeat", None

    send()
    tick = time.perf_counter() + args.period
    while True:
        if lockstep:
            got, values = receive(time.perf_counter() + 2.0)
            if got == "repeat":
                send()
                continue
            if got is None:
                return f"no command for 2 s in lockstep after {k} periods"
        else:
            got, values = None, None
            while time.perf_counter() < tick:
                g, v = receive(tick)
                if g in ("current", "stop"):
                    got, values = g, v
                    if g == "stop":
                        break
            tick += args.period
        if got == "stop":
            return f"the controller stopped the run after {k} periods"
        if got == "current":
            u, misses, held = list(values), 0, False
        else:
            misses, held = misses + 1, True
            if misses > args.watchdog:
                latched |= WATCHDOG
        recent[k % 100] = got == "current"
        arm.step([0.0] * link.n if latched else u)
        k += 1
        send()
        if latched and misses > args.watchdog + 1000:
            return "controller silent; safe state latched (zero torque)"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--listen", default="127.0.0.1:7700", help="HOST:PORT (port 0: any free one)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--lockstep", action="store_true", help="one period per command (default)")
    mode.add_argument("--realtime", action="store_true", help="the plant's own clock")
    p.add_argument("--model", type=pathlib.Path, default=ROOT / "robots" / "paper-2link.xml")
    p.add_argument("--period", type=float, default=0.001, help="control period [s]")
    p.add_argument("--substeps", type=int, default=4, help="RK4 steps per period")
    p.add_argument("--q0-deg", type=float, nargs="+", default=[10.0, -10.0])
    p.add_argument("--watchdog", type=int, default=10, help="periods a command is held")
    p.add_argument("--key-file", type=pathlib.Path)
    p.add_argument("--once", action="store_true", help="serve one session, then exit")
    p.add_argument("--idle-timeout", type=float, help="exit when nobody says hello for S s")
    args = p.parse_args()

    host, _, port = args.listen.rpartition(":")
    key = None
    if args.key_file:
        key = args.key_file.read_bytes().rstrip(b"\r\n")
    elif "FUZZYTRACK_KEY" in os.environ:
        key = os.environ["FUZZYTRACK_KEY"].encode()
    if key is not None and len(key) < 16:
        print(f"error: the key has {len(key)} bytes; at least 16 are needed", file=sys.stderr)
        return 2
    if not ipaddress.ip_address(host).is_loopback and key is None:
        print(f"error: --listen {args.listen} is not a loopback address: a shared key is "
              "required (--key-file FILE or FUZZYTRACK_KEY)", file=sys.stderr)
        return 2
    q0 = [math.radians(d) for d in args.q0_deg]
    arm = Arm(args.model, args.period, args.substeps, q0, [0.0] * len(q0))
    link = Link(arm.n, key)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((host, int(port)))
    where = "%s:%d" % sock.getsockname()
    mode_name = "realtime" if args.realtime else "lockstep"
    print(f"mujoco_plant: serving {args.model.name} ({arm.n} joints, {args.period * 1e3:g} ms, "
          f"{args.substeps} RK4 steps, {mode_name}) on udp://{where}", file=sys.stderr, flush=True)
    while True:
        deadline = time.monotonic() + args.idle_timeout if args.idle_timeout else None
        while True:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                print("mujoco_plant: nobody said hello", file=sys.stderr)
                return 1
            if not select.select([sock], [], [], left)[0]:
                continue
            packet, peer = sock.recvfrom(2048)
            c = link.command(packet)
            if c is not None and c[2] & HELLO:
                break
        ended = serve_session(sock, link, arm, args, peer, c[0])
        print(f"mujoco_plant: session with {peer[0]}:{peer[1]}: {ended}", file=sys.stderr,
              flush=True)
        if args.once:
            return 0


if __name__ == "__main__":
    sys.exit(main())
