#!/usr/bin/env python3
"""The device's DroneCAN node against the Python DroneCAN stack (PyPI `dronecan`) on vcan.

Runs inside the VM (tests/vm/guest_dronecan.sh) while strapcal-device serves UDS and DroneCAN
on the same interface. Each step prints "STEP name PASS|FAIL detail"; exit 0 when all passed.
Steps: dynamic node id allocation by the stack's allocator, discovery, GetNodeInfo fields, the
parameter list, set + SAVE + RestartNode, a refused read-only write, the zero-rate trigger,
RawIMU equal to the compensated UDS stream (read here from the raw 11-bit frames), and RawIMU
without a lost transfer while a UDS flash runs on the same bus (--flash-cmd).
"""
import argparse
import hashlib
import math
import socket
import struct
import subprocess
import sys
import threading
import time

import dronecan
from dronecan import uavcan

P = uavcan.protocol
EXPECTED_PARAMS = ["uavcan.node_id", "imu.rawimu_rate_hz", "comp.overload_hold_ms",
                   "field.bias_x_rad_s", "field.bias_y_rad_s", "field.bias_z_rad_s", "field.source",
                   "image.cal_id", "image.serial", "image.crc32c", "field.zero_rate",
                   "field.zero_rate_lat_udeg", "field.zero_rate_duration_s"]
failures = 0


def step(name, ok, detail=""):
    global failures
    print("STEP %s %s %s" % (name, "PASS" if ok else "FAIL", detail), flush=True)
    if not ok:
        failures += 1
    return ok


def crc32c(data):
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


class Client:
    def __init__(self, iface):
        # The stack's own SocketCAN driver: its python-can driver fails on the python-can of
        # PyPI (flush_tx_buffer is not implemented for socketcan there).
        from dronecan.driver.socketcan import SocketCAN
        self.node = dronecan.node.Node(SocketCAN(iface), node_id=127)
        self.monitor = dronecan.app.node_monitor.NodeMonitor(self.node)
        self.allocator = dronecan.app.dynamic_node_id.CentralizedServer(self.node, self.monitor)
        self.imu = []  # (source, transfer id, message)
        self.node.add_handler(uavcan.equipment.ahrs.RawIMU, self._on_imu)

    def _on_imu(self, e):
        self.imu.append((e.transfer.source_node_id, e.transfer.transfer_id, e.message))

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.node.spin(0.05)

    def call(self, req, dest, timeout=2.0, tries=3):
        for _ in range(tries):
            box = []
            self.node.request(req, dest, lambda e: box.append(e), timeout=timeout)
            end = time.monotonic() + timeout + 0.5
            while not box and time.monotonic() < end:
                self.node.spin(0.02)
            if box and box[0] is not None:
                return box[0].response
        return None

    def wait_node(self, pred, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.node.spin(0.1)
            for nid in self.monitor.get_all_node_id():
                if pred(nid):
                    return nid
        return None

    def param(self, dest, index=None, name="", value=None):
        req = P.param.GetSet.Request(index=index or 0, name=name)
        if value is not None:
            req.value = value
        return self.call(req, dest)


def value_of(v):
    tag = dronecan.get_active_union_field(v)
    return None if tag == "empty" else getattr(v, tag)


def name_of(r):
    return bytes(r.name).decode()


class StreamReader(threading.Thread):
    """Compensated sets of the UDS stream (docs/protocol.md, Sample stream), raw CAN_RAW."""

    def __init__(self, iface, base=0x180):
        super().__init__(daemon=True)
        self.s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        self.s.bind((iface,))
        self.s.settimeout(0.2)
        self.base, self.sets, self.run_flag = base, [], True
        self.start()

    def run(self):
        cur = {}
        while self.run_flag:
            try:
                fr = self.s.recv(16)
            except socket.timeout:
                continue
            cid, dlc = struct.unpack("<IB3x", fr[:8])
            if cid & 0x80000000 or not (self.base <= cid < self.base + 4) or dlc != 8:
                continue
            cur[cid - self.base] = fr[8:16]
            if cid - self.base == 3 and len(cur) == 4:
                v = struct.unpack("<6i", cur[0] + cur[1] + cur[2])
                kind = cur[3][7]
                if kind == 2:
                    self.sets.append((v[0] / 2.0**20, v[1] / 2.0**20, v[2] / 2.0**20,
                                      v[3] / 2.0**22, v[4] / 2.0**22, v[5] / 2.0**22))
                cur = {}


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def imu_matches(m, s):
    """RawIMU (integral / interval, and the float16 latest) against one compensated set."""
    dt = m.integration_interval
    vals = list(m.accelerometer_integral) + list(m.rate_gyro_integral)
    latest = list(m.accelerometer_latest) + list(m.rate_gyro_latest)
    for i in range(6):
        if abs(vals[i] / dt - s[i]) > 1e-6 * abs(s[i]) + 1e-7:
            return False
        if abs(latest[i] - s[i]) > abs(s[i]) * 2.0**-11 + 2.0**-24:
            return False
    return True


def consecutive(imu, dt_us):
    """Count RawIMU transfers lost: transfer ids and time stamps must advance by one period."""
    lost = 0
    for a, b in zip(imu, imu[1:]):
        gap = round((b[2].timestamp.usec - a[2].timestamp.usec) / dt_us)
        # A restart (the flash ends with an ECUReset) begins the transfer ids again at 0.
        if gap != 1 or ((a[1] + 1) % 32 != b[1] and b[1] != 0):
            lost += max(gap - 1, 1)
    return lost


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--image", required=True)
    ap.add_argument("--secret-file", required=True)
    ap.add_argument("--flash-cmd", help="a UDS flash to run while RawIMU streams")
    ap.add_argument("--restart-cmd", help="restarts the device process (power cycle)")
    ap.add_argument("--bench-cmd", help="restarts the device at --speed {X}: RawIMU max rate")
    a = ap.parse_args()
    c = Client(a.iface)
    stream = StreamReader(a.iface)

    nid = c.wait_node(lambda n: n != 127, 30)
    step("allocated_and_discovered", nid is not None and 1 <= nid <= 125, "node %s" % nid)
    if nid is None:
        return 1
    info = c.call(P.GetNodeInfo.Request(), nid)
    image = open(a.image, "rb").read()
    secret = bytes.fromhex(open(a.secret_file).read().strip())
    uid = hashlib.sha256(b"sc-uid:" + secret).digest()[:16]
    ok = info is not None and bytes(info.name).decode() == "org.strapcal.imu" \
        and info.software_version.image_crc == crc32c(image) \
        and info.software_version.optional_field_flags & 2 \
        and bytes(info.hardware_version.unique_id) == uid and info.status.health == 0
    step("get_node_info", ok, "%s" % (info and (bytes(info.name), hex(info.software_version.image_crc))))

    names = []
    for i in range(40):
        r = c.param(nid, index=i)
        if r is None or not name_of(r):
            break
        names.append((name_of(r), value_of(r.value)))
    step("params_listed", [n for n, _ in names] == EXPECTED_PARAMS, "%s" % names)

    r = c.param(nid, name="image.cal_id", value=P.param.Value(integer_value=1))
    before = dict(names).get("image.cal_id")
    step("read_only_refused", r is not None and value_of(r.value) == before and before not in (None, 1),
         "cal_id %s -> %s" % (before, r and value_of(r.value)))

    # RawIMU at the sample rate, compared with the compensated UDS stream.
    c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=200))
    c.imu.clear()
    stream.sets.clear()
    c.spin(3.0)
    imu = [x for x in c.imu if x[0] == nid]
    sets = list(stream.sets)
    start = next((k for k in range(len(sets)) if imu and imu_matches(imu[0][2], sets[k])), None)
    matched = 0
    if start is not None:
        for j, x in enumerate(imu):
            if start + j < len(sets) and imu_matches(x[2], sets[start + j]):
                matched += 1
    step("rawimu_equals_stream", len(imu) > 100 and matched >= len(imu) - 2,
         "%d RawIMU, %d stream sets, %d matched in order" % (len(imu), len(sets), matched))

    # Zero-rate trigger: the field bias stored (source 1 = zero-rate).
    c.param(nid, name="field.zero_rate_duration_s", value=P.param.Value(integer_value=2))
    r = c.param(nid, name="field.zero_rate", value=P.param.Value(boolean_value=1))
    started = r is not None and value_of(r.value) == 1
    end = time.monotonic() + 60
    while time.monotonic() < end:
        c.spin(0.5)
        r = c.param(nid, name="field.zero_rate")
        if r is not None and value_of(r.value) == 0:
            break
    src = c.param(nid, name="field.source")
    bx = c.param(nid, name="field.bias_x_rad_s")
    step("zero_rate_trigger_stores_bias", started and src is not None and value_of(src.value) == 1,
         "source %s, bias x %s" % (src and value_of(src.value), bx and value_of(bx.value)))

    # Set, save, restart: still set, under the new node id; and after a power cycle.
    c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=100))
    c.param(nid, name="uavcan.node_id", value=P.param.Value(integer_value=42))
    sv = c.call(P.param.ExecuteOpcode.Request(opcode=0), nid)
    rs = c.call(P.RestartNode.Request(magic_number=0xACCE551B1E), nid)
    back = c.wait_node(lambda n: n == 42, 20)
    rate = c.param(42, name="imu.rawimu_rate_hz") if back else None
    step("saved_set_after_restart", sv is not None and sv.ok and rs is not None and rs.ok and back == 42
         and rate is not None and value_of(rate.value) == 100,
         "save %s restart %s node %s rate %s" % (sv and sv.ok, rs and rs.ok, back, rate and value_of(rate.value)))
    if a.restart_cmd:
        subprocess.run(a.restart_cmd, shell=True, check=False)
        c.spin(2.0)
        rate = c.param(42, name="imu.rawimu_rate_hz")
        step("saved_set_after_power_cycle", rate is not None and value_of(rate.value) == 100,
             "rate %s" % (rate and value_of(rate.value)))

    # DroneCAN and a UDS flash on the same bus at once: no RawIMU lost, the flash verified.
    if a.flash_cmd:
        # At the sample rate, saved: the flash ends with an ECUReset, which reloads the settings.
        c.param(42, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=200))
        c.call(P.param.ExecuteOpcode.Request(opcode=0), 42)
        c.spin(0.5)
        c.imu.clear()
        proc = subprocess.Popen(a.flash_cmd, shell=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        while proc.poll() is None:
            c.node.spin(0.02)
        c.spin(0.5)
        out = proc.stdout.read().decode(errors="replace")
        imu = [x for x in c.imu if x[0] == 42]
        lost = consecutive(imu, 5000)
        step("flash_beside_dronecan", proc.returncode == 0 and len(imu) > 50 and lost == 0,
             "flash rc %s, %d RawIMU during it, %d lost; %s" % (proc.returncode, len(imu), lost,
                                                               out.strip().splitlines()[-1:]))

    if a.bench_cmd:
        best = 0
        for speed in (1, 2, 4, 8, 16):
            subprocess.run(a.bench_cmd.format(speed=speed), shell=True, check=False)
            c.wait_node(lambda n: n == 42, 10)
            c.param(42, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=200))
            c.spin(0.5)
            c.imu.clear()
            t0 = time.monotonic()
            c.spin(3.0)
            dt = time.monotonic() - t0
            imu = [x for x in c.imu if x[0] == 42]
            lost = consecutive(imu, 5000)
            hz = len(imu) / dt
            print("bench speed %d: %d RawIMU in %.2f s (%.0f Hz), %d lost" % (speed, len(imu), dt, hz, lost))
            if lost or len(imu) < 200 * speed * dt * 0.8:
                break
            best = max(best, 200 * speed)
        print("BENCH dronecan_rawimu_max_rate_hz %d Hz" % best)
    stream.run_flag = False
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
