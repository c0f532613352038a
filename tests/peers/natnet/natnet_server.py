#!/usr/bin/env python3
"""A NatNet server (Motive's unicast side) as osprey's independent test peer.

Written from the NatNet protocol's description (message ids, SERVERINFO, MODELDEF and FRAMEOFDATA
layouts per version), not from osprey's C++; Python's standard library only (socket, struct).

    natnet_server.py --version 4.1 [--rate 100] [--no-connection-info]

Binds 127.0.0.1 on a free command port and prints "PORT <n>" when ready. Then:
  NAT_CONNECT            -> SERVERINFO ("Motive", 3.1.0.0, the NatNet --version; the connection
                            info: clock 10 MHz, data port, unicast), and the client is streamed to
  NAT_KEEPALIVE          -> nothing (the client stays streamed to)
  NAT_REQUEST_MODELDEF   -> MODELDEF: marker set, rigid bodies base (1), bottle (2), ghost (3), a
                            skeleton, a camera, a force plate and a device
  NAT_ECHOREQUEST        -> NAT_ECHORESPONSE (the client's stamp, the server's)
  NAT_REQUEST "frame"    -> one FRAMEOFDATA (below); "truncated" -> a frame cut short (its header
                            says more); "cut" -> a frame cut inside its rigid bodies with a header
                            that agrees; "oversized" -> a frame with bytes past its header's size;
                            "unknown" -> a message of id 77; "huge" -> a rigid body count of 2^31-1
  anything else          -> NAT_UNRECOGNIZED_REQUEST
With --rate > 0 the last client gets a frame every 1/rate s. Exits when its parent is gone.

Every frame: marker sets "base" (3 markers) and "all" (5), 4 unlabeled markers; rigid bodies
base (1) at (0.5, 1.25, -2.0) yawed +90 deg about Motive's Y, tracked; bottle (2) at
(1.0, 0.1, 0.3) rolled 0.3 rad about x, tracked; ghost (3) untracked (zeros, params 0); a skeleton
of 2 bones; in 4.1 an asset (1 bone, 2 markers); 6 labeled markers; a force plate of 2 channels x 3
samples; a device of 1 channel x 2 samples; the suffix: timecode, timestamp = frame / 120 s,
mid-exposure = frame x 83333 ticks, data received +20000, transmit +50000 ticks (5 ms at 10 MHz),
and the end-of-data tag.
"""

import argparse
import math
import os
import select
import socket
import struct
import sys
import time

CONNECT, SERVERINFO, REQUEST, RESPONSE, REQUEST_MODELDEF, MODELDEF = 0, 1, 2, 3, 4, 5
FRAMEOFDATA, KEEPALIVE, ECHOREQUEST, ECHORESPONSE, UNRECOGNIZED = 7, 10, 12, 13, 100
CLOCK_HZ = 10_000_000


def message(msg_id, payload):
    return struct.pack("<HH", msg_id, len(payload)) + payload


def cstr(text):
    return text.encode() + b"\0"


class Layout:
    """How one NatNet version lays sections out."""

    def __init__(self, major, minor):
        self.major, self.minor = major, minor
        self.sizes = (major, minor) >= (4, 1)

    def section(self, count, body):
        """count i32, [byte count i32 (4.1+)], body."""
        head = struct.pack("<i", count)
        if self.sizes:
            head += struct.pack("<i", len(body))
        return head + body


def rigid_body(rb_id, pos, quat_xyzw, error, tracked):
    return struct.pack("<i3f4ffh", rb_id, *pos, *quat_xyzw, error, 1 if tracked else 0)


BODIES = [
    # id, name, position (Motive axes), quaternion qx qy qz qw, tracked
    (1, "base", (0.5, 1.25, -2.0), (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)), True),
    (2, "bottle", (1.0, 0.1, 0.3), (math.sin(0.15), 0.0, 0.0, math.cos(0.15)), True),
    (3, "ghost", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), False),
]


def frame_payload(layout, number):
    out = struct.pack("<i", number)
    sets = b""
    for name, n in (("base", 3), ("all", 5)):
        sets += cstr(name) + struct.pack("<i", n) + b"".join(struct.pack("<3f", i, -i, 0.5 * i) for i in range(n))
    out += layout.section(2, sets)
    out += layout.section(4, b"".join(struct.pack("<3f", 9.0, 9.0, float(i)) for i in range(4)))
    out += layout.section(len(BODIES), b"".join(rigid_body(i, p, q, 0.0004 if t else 0.0, t)
                                                 for i, _, p, q, t in BODIES))
    bones = b"".join(rigid_body(100 + k, (k, k, k), (0, 0, 0, 1), 0.001, True) for k in range(2))
    out += layout.section(1, struct.pack("<ii", 50, 2) + bones)
    if layout.sizes:
        asset = struct.pack("<ii", 60, 1) + rigid_body(61, (1, 2, 3), (0, 0, 0, 1), 0.0, True)
        asset += struct.pack("<i", 2) + b"".join(struct.pack("<i3ffhf", 62 + k, 0, 0, k, 0.01, 0, 0.0)
                                                  for k in range(2))
        out += layout.section(1, asset)
    out += layout.section(6, b"".join(struct.pack("<i3ffhf", (1 << 16) | k, k, 0, 0, 0.014, 4, 0.0001)
                                      for k in range(6)))
    plate = struct.pack("<ii", 7, 2) + b"".join(struct.pack("<i3f", 3, 1.0, 2.0, 3.0) for _ in range(2))
    out += layout.section(1, plate)
    device = struct.pack("<ii", 8, 1) + struct.pack("<i2f", 2, 0.5, 0.25)
    out += layout.section(1, device)
    mid = number * 83333
    out += struct.pack("<IId", 0x01020304, 0, number / 120.0)
    out += struct.pack("<QQQ", mid, mid + 20000, mid + 50000)
    if layout.major >= 4:
        out += struct.pack("<II", 1000 + number, 0)
    out += struct.pack("<h", 0)
    out += struct.pack("<i", 0)  # end of data
    return out


def rigid_body_description(layout, rb_id, name, markers=2):
    out = cstr(name) + struct.pack("<ii3f", rb_id, -1, 0.0, 0.0, 0.0)
    out += struct.pack("<i", markers)
    out += b"".join(struct.pack("<3f", 0.01 * k, 0.0, 0.0) for k in range(markers))
    out += b"".join(struct.pack("<i", k + 1) for k in range(markers))
    if layout.major >= 4:
        out += b"".join(cstr("%s_m%d" % (name, k)) for k in range(markers))
    return out


def model_def_payload(layout):
    datasets = []
    datasets.append((0, cstr("all") + struct.pack("<i", 2) + cstr("m1") + cstr("m2")))
    for rb_id, name, _, _, _ in BODIES:
        datasets.append((1, rigid_body_description(layout, rb_id, name)))
    datasets.append((2, cstr("walker") + struct.pack("<ii", 50, 2) +
                     rigid_body_description(layout, 100, "hip", 1) + rigid_body_description(layout, 101, "knee", 1)))
    datasets.append((5, cstr("cam1") + struct.pack("<3f4f", 1, 2, 3, 0, 0, 0, 1)))
    # A force plate and a device (4.1 clients skip them by their sizes, older ones walk them).
    plate = struct.pack("<i", 7) + cstr("FP-1") + struct.pack("<2f3f", 0.6, 0.4, 0.0, 0.0, 0.0)
    plate += struct.pack("<144f", *([0.5] * 144)) + struct.pack("<12f", *range(12))
    plate += struct.pack("<iii", 1, 2, 2) + cstr("Fx") + cstr("Fy")
    datasets.append((3, plate))
    device = struct.pack("<i", 8) + cstr("daq") + cstr("SN-1") + struct.pack("<iii", 1, 2, 1) + cstr("ch0")
    datasets.append((4, device))
    out = struct.pack("<i", len(datasets))
    for kind, body in datasets:
        out += struct.pack("<i", kind)
        if layout.sizes:
            out += struct.pack("<i", len(body))
        out += body
    return out


def server_info_payload(version, connection_info, data_port):
    name = b"Motive".ljust(256, b"\0")
    out = name + bytes([3, 1, 0, 0]) + bytes(version + [0] * (4 - len(version)))
    if connection_info:
        out += struct.pack("<QHB4B", CLOCK_HZ, data_port, 0, 239, 255, 42, 99)
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--version", default="4.1")
    parser.add_argument("--rate", type=float, default=0.0)
    parser.add_argument("--port", type=int, default=0)
    parser.add_argument("--no-connection-info", action="store_true")
    args = parser.parse_args()
    version = [int(x) for x in args.version.split(".")]
    layout = Layout(version[0], version[1])

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", args.port))
    port = sock.getsockname()[1]
    print("PORT %d" % port, flush=True)
    parent = os.getppid()
    client = None
    number = 0
    period = 1.0 / args.rate if args.rate > 0 else None
    next_frame = time.monotonic()

    def send_frame(payload):
        nonlocal number
        if client is not None:
            sock.sendto(message(FRAMEOFDATA, payload), client)

    while os.getppid() == parent:
        timeout = 0.2
        if period is not None and client is not None:
            timeout = max(0.0, min(timeout, next_frame - time.monotonic()))
        readable, _, _ = select.select([sock], [], [], timeout)
        if period is not None and client is not None and time.monotonic() >= next_frame:
            number += 1
            send_frame(frame_payload(layout, number))
            next_frame += period
            if next_frame < time.monotonic():
                next_frame = time.monotonic() + period
        if not readable:
            continue
        data, sender = sock.recvfrom(65536)
        if len(data) < 4:
            continue
        msg_id, size = struct.unpack_from("<HH", data)
        body = data[4:4 + size]
        if msg_id == CONNECT:
            client = sender
            next_frame = time.monotonic()
            sock.sendto(message(SERVERINFO, server_info_payload(version, not args.no_connection_info, port)), sender)
        elif msg_id == KEEPALIVE:
            client = sender
        elif msg_id == REQUEST_MODELDEF:
            sock.sendto(message(MODELDEF, model_def_payload(layout)), sender)
        elif msg_id == ECHOREQUEST and len(body) >= 8:
            (stamp,) = struct.unpack_from("<Q", body)
            sock.sendto(message(ECHORESPONSE, struct.pack("<QQ", stamp, time.monotonic_ns() // 100)), sender)
        elif msg_id == REQUEST:
            command = body.split(b"\0", 1)[0].decode(errors="replace")
            client = sender
            number += 1
            payload = frame_payload(layout, number)
            if command == "frame":
                sock.sendto(message(FRAMEOFDATA, payload), sender)
            elif command == "truncated":
                sock.sendto(message(FRAMEOFDATA, payload)[:-10], sender)
            elif command == "cut":
                sock.sendto(message(FRAMEOFDATA, payload[:60]), sender)
            elif command == "oversized":
                sock.sendto(message(FRAMEOFDATA, payload) + bytes(16), sender)
            elif command == "unknown":
                sock.sendto(message(77, b"\1\2\3\4"), sender)
            elif command == "huge":
                # frame number, marker sets, legacy markers, then a rigid body count of 2^31 - 1.
                head = payload[:4] + layout.section(0, b"") + layout.section(0, b"")
                bad = head + struct.pack("<i", 0x7FFFFFFF) + (struct.pack("<i", 0) if layout.sizes else b"")
                sock.sendto(message(FRAMEOFDATA, bad + bytes(40)), sender)
            else:
                sock.sendto(message(UNRECOGNIZED, b""), sender)
    return 0


if __name__ == "__main__":
    sys.exit(main())
