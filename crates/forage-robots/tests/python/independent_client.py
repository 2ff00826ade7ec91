"""An independent ROS 2-over-Zenoh robot body: not forage's code.

It speaks rmw_zenoh's wire format with the PyPI package `eclipse-zenoh` and
its own CDR and attachment coding (the `struct` module, written from the
CDR rules and rmw_zenoh's sources, not from forage's Rust): per robot it
subscribes to `/<ns>/cmd_vel` (geometry_msgs/msg/Twist), follows the last
command as a unicycle, and publishes `/<ns>/odom` (nav_msgs/msg/Odometry)
with rmw_zenoh's 33-byte attachment. It is also the Zenoh router (as
`rmw_zenohd` is) on the endpoint it is given, and it reads the ROS 2 graph
(rmw_zenoh's liveliness tokens) to check the other side declared itself.

Prints `ready` once listening, then, when stopped (SIGTERM or `--until-idle`
seconds without a command after the first), one JSON line with what it saw.
"""

import argparse
import json
import math
import os
import signal
import struct
import sys
import threading
import time

import zenoh

# RIHS01 type hashes (ROS 2 Jazzy; the same from the PyPI package rosbags'
# Typestore.hash_rihs01 and ROS 2's generated code).
TWIST_HASH = "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
ODOM_HASH = "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0"
TWIST_DDS = "geometry_msgs::msg::dds_::Twist_"
ODOM_DDS = "nav_msgs::msg::dds_::Odometry_"


def decode_twist(payload):
    """(linear.x, linear.y, linear.z, angular.x, angular.y, angular.z)."""
    if len(payload) < 52 or payload[:2] not in (b"\x00\x01", b"\x00\x00"):
        raise ValueError("not a CDR Twist: %d bytes, header %s" % (len(payload), payload[:4].hex()))
    order = "<" if payload[1] == 1 else ">"
    # Six doubles from offset 0 after the 4-byte header: aligned already.
    return struct.unpack_from(order + "6d", payload, 4)


def decode_attachment(att):
    """rmw_zenoh's attachment: int64 sequence, int64 source time (ns), LEB128 16, 16-byte GID."""
    if len(att) != 33 or att[16] != 16:
        raise ValueError("attachment of %d bytes: %s" % (len(att), att.hex()))
    seq, stamp = struct.unpack_from("<qq", att, 0)
    return seq, stamp, att[17:]


class CdrOut:
    """Little-endian plain CDR: align each primitive to its size after the 4-byte header."""

    def __init__(self):
        self.b = bytearray(b"\x00\x01\x00\x00")

    def _align(self, n):
        while (len(self.b) - 4) % n:
            self.b.append(0)

    def i32(self, v):
        self._align(4)
        self.b += struct.pack("<i", v)

    def u32(self, v):
        self._align(4)
        self.b += struct.pack("<I", v)

    def f64(self, *vs):
        for v in vs:
            self._align(8)
            self.b += struct.pack("<d", v)

    def string(self, s):
        data = s.encode()
        self.u32(len(data) + 1)
        self.b += data + b"\x00"


def encode_odometry(stamp_ns, x, y, yaw, v, w):
    out = CdrOut()
    out.i32(stamp_ns // 1_000_000_000)
    out.u32(stamp_ns % 1_000_000_000)
    out.string("odom")
    out.string("base_footprint")
    out.f64(x, y, 0.0)
    out.f64(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    out.f64(*([0.0] * 36))
    out.f64(v, 0.0, 0.0, 0.0, 0.0, w)
    out.f64(*([0.0] * 36))
    return bytes(out.b)


class Robot:
    def __init__(self, session, domain, ns, gid):
        self.lock = threading.Lock()
        self.x = self.y = self.yaw = 0.0
        self.cmd = (0.0, 0.0)
        self.cmd_at = None
        self.commands = 0
        self.bad = 0
        self.gaps = 0
        self.last_seq = None
        self.seq_out = 0
        self.gid = gid
        base = "%d/%s" % (domain, ns)
        self.cmd_key = "%s/cmd_vel/%s/%s" % (base, TWIST_DDS, TWIST_HASH)
        self.odom_key = "%s/odom/%s/%s" % (base, ODOM_DDS, ODOM_HASH)
        self.pub = session.declare_publisher(self.odom_key)
        self.sub = session.declare_subscriber(self.cmd_key, self.on_cmd)

    def on_cmd(self, sample):
        try:
            lx, _, _, _, _, az = decode_twist(bytes(sample.payload.to_bytes()))
            att = sample.attachment
            if att is None:
                raise ValueError("no attachment (rmw_zenoh drops such samples)")
            seq, _, _ = decode_attachment(bytes(att.to_bytes()))
        except ValueError as e:
            with self.lock:
                self.bad += 1
            print("bad cmd_vel:", e, file=sys.stderr)
            return
        with self.lock:
            if self.last_seq is not None and seq > self.last_seq + 1:
                self.gaps += seq - self.last_seq - 1
            self.last_seq = seq
            self.cmd = (lx, az)
            self.cmd_at = time.monotonic()
            self.commands += 1

    def step(self, dt, watchdog):
        with self.lock:
            v, w = self.cmd
            if self.cmd_at is None or time.monotonic() - self.cmd_at > watchdog:
                v, w = 0.0, 0.0
            # Euler at 200 Hz: plenty for a unicycle.
            self.x += v * math.cos(self.yaw) * dt
            self.y += v * math.sin(self.yaw) * dt
            self.yaw = math.atan2(math.sin(self.yaw + w * dt), math.cos(self.yaw + w * dt))
            return self.x, self.y, self.yaw, v, w

    def publish(self, pose):
        stamp = time.time_ns()
        self.seq_out += 1
        att = struct.pack("<qqB", self.seq_out, stamp, 16) + self.gid
        self.pub.put(encode_odometry(stamp, *pose), attachment=att)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--listen", required=True)
    ap.add_argument("--robots", type=int, default=1)
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--odom-rate", type=float, default=20.0)
    ap.add_argument("--until-idle", type=float, default=5.0)
    args = ap.parse_args()

    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([args.listen]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)

    robots = [Robot(session, args.domain, "robot_%d" % i, os.urandom(16)) for i in range(args.robots)]
    tokens = set()

    def on_token(sample):
        if sample.kind == zenoh.SampleKind.PUT:
            tokens.add(str(sample.key_expr))

    graph = session.liveliness().declare_subscriber("@ros2_lv/%d/**" % args.domain, on_token, history=True)

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    print("ready", flush=True)
    dt = 0.005
    next_odom = time.monotonic()
    next_tick = time.monotonic()
    while not stop.is_set():
        now = time.monotonic()
        poses = [r.step(dt, 0.5) for r in robots]
        if now >= next_odom:
            next_odom += 1.0 / args.odom_rate
            for r, p in zip(robots, poses):
                r.publish(p)
        heard = [r.cmd_at for r in robots if r.cmd_at is not None]
        if heard and now - max(heard) > args.until_idle:
            break
        next_tick += dt
        time.sleep(max(0.0, next_tick - time.monotonic()))

    summary = {
        "commands": [r.commands for r in robots],
        "bad": [r.bad for r in robots],
        "gaps": [r.gaps for r in robots],
        "final_cmd": [list(r.cmd) for r in robots],
        "tokens": sorted(tokens),
    }
    graph.undeclare()
    session.close()
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
