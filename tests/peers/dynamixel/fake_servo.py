#!/usr/bin/env python3
"""A chain of fake Dynamixel XM430 servos (Protocol 2.0) on a pseudo-terminal: an independent peer
for osprey's hand-written Dynamixel codec (tests/peers/dynamixel/README.md).

Written from the protocol's published description (ROBOTIS e-Manual, "Protocol 2.0" and the XM430
control table), not from osprey's C++: its own CRC (bit by bit from the polynomial, where osprey uses
a table), its own byte stuffing (bytes.replace) and its own packet framing. Python standard library
only (os, pty, select, termios).

    fake_servo.py --ids 1,2,3 [--model 1020] [--alert-id N]

prints "SLAVE /dev/pts/N" on stdout once the pseudo-terminal is ready, then answers until SIGTERM
or until the process that started it (the test) is gone.
"""
import argparse
import os
import pty
import select
import signal
import sys
import termios
import tty

HEADER = b"\xff\xff\xfd\x00"
PING, READ, WRITE, REBOOT, STATUS, SYNC_READ, SYNC_WRITE = 0x01, 0x02, 0x03, 0x08, 0x55, 0x82, 0x83
BROADCAST = 0xFE
ERR_INSTRUCTION, ERR_CRC, ERR_RANGE, ERR_LENGTH, ERR_LIMIT, ERR_ACCESS = 2, 3, 4, 5, 6, 7
ALERT = 0x80

# XM430 control table addresses used here.
MODEL, FIRMWARE, ID, OPERATING_MODE = 0, 6, 7, 11
CURRENT_LIMIT, MAX_POSITION, MIN_POSITION = 38, 48, 52
TORQUE_ENABLE, HARDWARE_ERROR = 64, 70
GOAL_POSITION, PRESENT_CURRENT, PRESENT_VELOCITY, PRESENT_POSITION = 116, 126, 128, 132
TABLE_SIZE = 147
OVERLOAD = 0x20


def crc16(data, crc=0):
    """CRC-16, polynomial x^16 + x^15 + x^2 + 1 (0x8005), initial 0, MSB first, no final XOR."""
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def stuff(region):
    # FF FF FD cannot overlap itself (FD is not FF), so a left-to-right replace is the rule.
    return region.replace(b"\xff\xff\xfd", b"\xff\xff\xfd\xfd")


def unstuff(region):
    return region.replace(b"\xff\xff\xfd\xfd", b"\xff\xff\xfd")


def status_packet(servo_id, error, params=b""):
    region = stuff(bytes([STATUS, error]) + bytes(params))
    length = len(region) + 2
    body = HEADER + bytes([servo_id, length & 0xFF, length >> 8]) + region
    crc = crc16(body)
    return body + bytes([crc & 0xFF, crc >> 8])


class Servo:
    def __init__(self, servo_id, model, alert):
        self.table = bytearray(TABLE_SIZE)
        self.table[MODEL:MODEL + 2] = model.to_bytes(2, "little")
        self.table[FIRMWARE] = 46
        self.table[ID] = servo_id
        self.table[OPERATING_MODE] = 3
        self.table[CURRENT_LIMIT:CURRENT_LIMIT + 2] = (1193).to_bytes(2, "little")
        self.table[MAX_POSITION:MAX_POSITION + 4] = (4095).to_bytes(4, "little")
        self.table[MIN_POSITION:MIN_POSITION + 4] = (0).to_bytes(4, "little")
        start = 2048 + 100 * servo_id
        self.table[GOAL_POSITION:GOAL_POSITION + 4] = start.to_bytes(4, "little")
        self.table[PRESENT_POSITION:PRESENT_POSITION + 4] = start.to_bytes(4, "little")
        self.alert = alert
        if alert:
            self.table[HARDWARE_ERROR] = OVERLOAD

    @property
    def id(self):
        return self.table[ID]

    def alert_bit(self):
        return ALERT if self.table[HARDWARE_ERROR] else 0

    def read(self, address, length):
        if address + length > TABLE_SIZE or length == 0:
            return ERR_RANGE, b""
        return 0, bytes(self.table[address:address + length])

    def write(self, address, data):
        """The error code of writing `data` at `address` (0 when done)."""
        if address + len(data) > TABLE_SIZE or not data:
            return ERR_RANGE
        if address < TORQUE_ENABLE and self.table[TORQUE_ENABLE]:
            return ERR_ACCESS  # EEPROM is locked while the torque is on
        if address == GOAL_POSITION and len(data) == 4:
            goal = int.from_bytes(data, "little", signed=True)
            low = int.from_bytes(self.table[MIN_POSITION:MIN_POSITION + 4], "little", signed=True)
            high = int.from_bytes(self.table[MAX_POSITION:MAX_POSITION + 4], "little", signed=True)
            if goal < low or goal > high:
                return ERR_LIMIT
        if address == HARDWARE_ERROR:
            return ERR_ACCESS  # read only
        self.table[address:address + len(data)] = data
        if address <= GOAL_POSITION < address + len(data) and self.table[TORQUE_ENABLE]:
            # The fake moves at once: the present position is the goal.
            self.table[PRESENT_POSITION:PRESENT_POSITION + 4] = self.table[GOAL_POSITION:GOAL_POSITION + 4]
        return 0


class Chain:
    def __init__(self, servos):
        self.servos = {s.id: s for s in servos}
        self.buffer = b""
        self.counts = {"packets": 0, "bad_crc": 0}

    def feed(self, data):
        """Bytes from the master; returns the bytes to answer."""
        self.buffer += data
        out = b""
        while True:
            start = self.buffer.find(HEADER)
            if start < 0:
                self.buffer = self.buffer[-3:]  # a header may be split across reads
                return out
            self.buffer = self.buffer[start:]
            if len(self.buffer) < 7:
                return out
            length = self.buffer[5] | (self.buffer[6] << 8)
            if length < 3 or length > 1024:
                self.buffer = self.buffer[1:]
                continue
            total = 7 + length
            if len(self.buffer) < total:
                return out
            packet, self.buffer = self.buffer[:total], self.buffer[total:]
            if crc16(packet[:-2]) != (packet[-2] | (packet[-1] << 8)):
                self.counts["bad_crc"] += 1
                continue
            self.counts["packets"] += 1
            region = unstuff(packet[7:-2])
            out += self.handle(packet[4], region[0], region[1:])

    def handle(self, target, instruction, params):
        if instruction == STATUS:
            return b""
        if instruction == SYNC_READ and target == BROADCAST:
            address = params[0] | (params[1] << 8)
            length = params[2] | (params[3] << 8)
            out = b""
            for servo_id in params[4:]:
                servo = self.servos.get(servo_id)
                if servo:
                    error, data = servo.read(address, length)
                    out += status_packet(servo.id, error | servo.alert_bit(), data)
            return out
        if instruction == SYNC_WRITE and target == BROADCAST:
            address = params[0] | (params[1] << 8)
            length = params[2] | (params[3] << 8)
            block = params[4:]
            for i in range(0, len(block) - length, length + 1):
                servo = self.servos.get(block[i])
                if servo:
                    servo.write(address, block[i + 1:i + 1 + length])
            return b""
        if target == BROADCAST:
            targets = sorted(self.servos.values(), key=lambda s: s.id)
            reply = instruction == PING  # a broadcast PING is answered by every servo, in id order
        else:
            targets = [self.servos[target]] if target in self.servos else []
            reply = True
        out = b""
        for servo in targets:
            error, data = 0, b""
            if instruction == PING:
                data = bytes(servo.table[MODEL:MODEL + 2]) + bytes([servo.table[FIRMWARE]])
            elif instruction == READ:
                if len(params) != 4:
                    error = ERR_LENGTH
                else:
                    error, data = servo.read(params[0] | (params[1] << 8), params[2] | (params[3] << 8))
            elif instruction == WRITE:
                error = ERR_LENGTH if len(params) < 3 else servo.write(params[0] | (params[1] << 8), params[2:])
            elif instruction == REBOOT:
                servo.table[TORQUE_ENABLE] = 0
            else:
                error = ERR_INSTRUCTION
            if reply:
                out += status_packet(servo.id, error | servo.alert_bit(), data)
        return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ids", default="1", help="servo ids on the chain, comma separated")
    parser.add_argument("--model", type=int, default=1020, help="model number (1020: XM430-W350)")
    parser.add_argument("--alert-id", type=int, default=0, help="this servo reports an overload (alert bit)")
    args = parser.parse_args()
    ids = [int(x) for x in args.ids.split(",") if x]
    chain = Chain([Servo(i, args.model, i == args.alert_id) for i in ids])

    master, slave = pty.openpty()
    tty.setraw(master)
    tty.setraw(slave)
    attrs = termios.tcgetattr(slave)
    attrs[3] &= ~termios.ECHO
    termios.tcsetattr(slave, termios.TCSANOW, attrs)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    print("SLAVE " + os.ttyname(slave), flush=True)

    parent = os.getppid()
    while True:
        ready, _, _ = select.select([master], [], [], 0.5)
        if os.getppid() != parent:
            return  # the test that started us is gone
        if master in ready:
            try:
                data = os.read(master, 4096)
            except OSError:
                continue  # no one has the slave open (yet)
            answer = chain.feed(data)
            if answer:
                os.write(master, answer)


if __name__ == "__main__":
    main()
