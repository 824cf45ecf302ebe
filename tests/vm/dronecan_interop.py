#!/usr/bin/env python3
"""The device's DroneCAN node against the Python DroneCAN stack (PyPI `dronecan`) on vcan.

Runs inside the VM (tests/vm/guest_dronecan.sh) while strapcal-device serves UDS and DroneCAN
on the same interface. Each step prints "STEP name PASS|FAIL detail"; exit 0 when all passed.
Steps: discovery of the node under its fixed id (--node), GetNodeInfo fields, the parameter list,
a refused read-only write, RawIMU equal to the compensated UDS stream (its 11-bit frames read
from the guest's candump log), the zero-rate trigger, set + SAVE + RestartNode and a power cycle, RawIMU without a
lost transfer while a UDS flash runs on the same bus (--flash-cmd), the RawIMU rate benchmark
(--bench-cmd), and last dynamic node id allocation by the stack's own allocator
(CentralizedServer): node id 0 saved, restarted, allocated, and heard again under that id.
"""
import argparse
import logging
import hashlib
import os
import math
import socket
import struct
import subprocess
import sys
import time

import dronecan
from dronecan import uavcan

P = uavcan.protocol
EXPECTED_PARAMS = ["uavcan.node_id", "imu.rawimu_rate_hz", "comp.overload_hold_ms",
                   "field.bias_x_rad_s", "field.bias_y_rad_s", "field.bias_z_rad_s", "field.source",
                   "image.cal_id", "image.serial", "image.crc32c", "field.zero_rate",
                   "field.zero_rate_lat_udeg", "field.zero_rate_duration_s"]
failures = 0
SAMPLE_RATE_HZ = 200  # the device's sample rate (its replayed session), for consecutive()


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
        drv = SocketCAN(iface)
        big_rcvbuf(drv.socket)
        # Only 29-bit frames reach the stack: the 11-bit stream and ISO-TP are not its business.
        drv.socket.setsockopt(101, 1, struct.pack("=II", 0x80000000, 0x80000000))
        self.node = dronecan.node.Node(drv, node_id=127)
        self.stack_errors = 0  # transfers the stack refused (a frame lost before it read it)
        self.monitor = dronecan.app.node_monitor.NodeMonitor(self.node)
        self.allocator = dronecan.app.dynamic_node_id.CentralizedServer(self.node, self.monitor)
        self.imu = []  # (source, transfer id, message)
        self.status = []  # (time, source, uptime_sec)
        self.node.add_handler(uavcan.equipment.ahrs.RawIMU, self._on_imu)
        self.node.add_handler(P.NodeStatus, self._on_status)

    def _on_status(self, e):
        self.status.append((time.monotonic(), e.transfer.source_node_id, e.message.uptime_sec))

    def _on_imu(self, e):
        self.imu.append((e.transfer.source_node_id, e.transfer.transfer_id, e.message))

    def spin_once(self, seconds):
        # The stack's spin raises on a transfer it cannot reassemble; the test counts those.
        try:
            self.node.spin(seconds)
        except dronecan.transport.TransferError:
            self.stack_errors += 1

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin_once(0.05)

    def call(self, req, dest, timeout=2.0, tries=3):
        for _ in range(tries):
            box = []
            self.node.request(req, dest, lambda e: box.append(e), timeout=timeout)
            end = time.monotonic() + timeout + 0.5
            while not box and time.monotonic() < end:
                self.spin_once(0.02)
            if box and box[0] is not None:
                return box[0].response
        return None

    def wait_node(self, pred, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin_once(0.1)
            for nid in self.monitor.get_all_node_id():
                if pred(nid):
                    return nid
        return None

    def param(self, dest, index=None, name="", value=None):
        req = P.param.GetSet.Request(index=index or 0, name=name)
        if value is not None:
            req.value = value
        return self.call(req, dest)


def big_rcvbuf(sock):
    """4 MiB receive buffer (SO_RCVBUFFORCE, root in the VM): a slow reader under TCG must not
    lose frames to the socket's default queue during a burst."""
    try:
        sock.setsockopt(socket.SOL_SOCKET, 33, 4 << 20)
    except OSError:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)


def value_of(v):
    tag = dronecan.get_active_union_field(v)
    return None if tag == "empty" else getattr(v, tag)


def name_of(r):
    return bytes(r.name).decode()


def stream_sets(candump_log, offset, t_from, t_to, base=0x180):
    """Compensated sets of the UDS stream (docs/protocol.md, Sample stream) received between two
    wall-clock times, read from the guest's candump log (a C reader: a Python one in this
    process would take the CPU the stack needs under TCG)."""
    sets, cur = [], {}
    with open(candump_log) as f:
        f.seek(offset)
        f.readline()  # a partial line
        for line in f:
            parts = line.split()
            if len(parts) < 3 or "#" not in parts[2]:
                continue
            cid_s, data = parts[2].split("#", 1)
            if len(cid_s) != 3 or len(data) != 16:
                continue
            t, cid = float(parts[0].strip("()")), int(cid_s, 16)
            if not base <= cid < base + 4 or not t_from <= t <= t_to:
                continue
            cur[cid - base] = bytes.fromhex(data)
            if cid - base == 3 and len(cur) == 4:
                v = struct.unpack("<6i", cur[0] + cur[1] + cur[2])
                if cur[3][7] == 2:
                    sets.append((v[0] / 2.0**20, v[1] / 2.0**20, v[2] / 2.0**20,
                                 v[3] / 2.0**22, v[4] / 2.0**22, v[5] / 2.0**22))
                cur = {}
    return sets


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def imu_matches(m, window):
    """RawIMU against the compensated sets it integrates (window, the last = the latest sample):
    integral / interval = their mean (float32), the float16 latest = the last set."""
    dt = m.integration_interval
    vals = list(m.accelerometer_integral) + list(m.rate_gyro_integral)
    latest = list(m.accelerometer_latest) + list(m.rate_gyro_latest)
    for i in range(6):
        mean = sum(w[i] for w in window) / len(window)
        if abs(vals[i] / dt - mean) > 1e-6 * abs(mean) + 1e-7:
            return False
        if abs(latest[i] - window[-1][i]) > abs(window[-1][i]) * 2.0**-11 + 2.0**-24:
            return False
    return True


def matched_in_order(imu, sets, k, unmatched=None):
    """How many RawIMU messages match k consecutive stream sets, each after the previous.
    unmatched (a list): gets (index, transfer id, timestamp) of those that match none."""
    pos, matched = k - 1, 0
    for n, x in enumerate(imu):
        for i in range(pos, min(len(sets), pos + 400)):
            if imu_matches(x[2], sets[i - k + 1:i + 1]):
                matched, pos = matched + 1, i + k
                break
        else:
            if unmatched is not None:
                unmatched.append((n, x[1], x[2].timestamp.usec))
    return matched


def consecutive(imu, dt_us, gaps=None):
    """Count RawIMU transfers lost. Each RawIMU integrates the samples since the previous one, so
    its timestamp must advance by its own integration_interval (within half a sample period,
    --sample-rate): any lost transfer, or samples left out of every transfer, shows as time not
    covered. Transfer ids must advance by one, except that a node restart (RestartNode, the
    ECUReset that ends a UDS flash) begins them again at 0, as the specification allows; a
    process restart also restarts the sample clock (a new sequence, not a loss).
    gaps (a list): gets (transfer id, timestamp, interval) before and after each loss."""
    lost = 0
    half = 500000 // SAMPLE_RATE_HZ
    for a, b in zip(imu, imu[1:]):
        ta, tb = a[2].timestamp.usec, b[2].timestamp.usec
        if b[1] == 0 and tb < ta:
            continue
        step = tb - ta
        interval_us = b[2].integration_interval * 1e6
        tid_ok = (a[1] + 1) % 32 == b[1] or b[1] == 0
        if abs(step - interval_us) > half or not tid_ok:
            lost += max(round((step - interval_us) / dt_us), 1)
            if gaps is not None:
                gaps.append(((a[1], ta), (b[1], tb, round(interval_us))))
    return lost


class AllocLog(logging.Handler):
    """The allocator's own account of what it granted ("Allocated node ID N to node ...")."""

    def __init__(self):
        super().__init__(logging.INFO)
        self.granted = []

    def emit(self, record):
        msg = record.getMessage()
        if "Allocated node ID" in msg:
            self.granted.append(msg)


def check_basics(c, a, nid):
    """GetNodeInfo, the parameter list, a refused read-only write; returns the list."""
    info = c.call(P.GetNodeInfo.Request(), nid)
    image = open(a.image, "rb").read()
    secret = bytes.fromhex(open(a.secret_file).read().strip())
    uid = hashlib.sha256(b"sc-uid:" + secret).digest()[:16]
    ok = info is not None and bytes(info.name).decode() == "org.strapcal.imu" \
        and info.software_version.image_crc == crc32c(image) \
        and info.software_version.optional_field_flags & 2 \
        and bytes(info.hardware_version.unique_id) == uid and info.status.health == 0
    step("get_node_info", ok, str(info and (bytes(info.name), hex(info.software_version.image_crc))))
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


def check_rawimu_stream(c, a, nid):
    """RawIMU at --rate, compared with the compensated UDS stream (200 Hz) of the same seconds.
    The log is read from before the rate is set: under TCG the stack can be a few hundred ms
    behind the bus, so the first RawIMU it hands over integrate sets logged before it did."""
    offset = os.path.getsize(a.candump_log)
    c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=a.rate))
    c.spin(0.3)
    c.imu.clear()
    t0 = time.time()
    c.spin(4.0)
    imu = [x for x in c.imu if x[0] == nid]
    time.sleep(0.5)  # candump writes what it has
    sets = stream_sets(a.candump_log, offset, t0 - 3.0, time.time())
    unmatched = []
    matched = matched_in_order(imu, sets, 200 // a.rate, unmatched)
    step("rawimu_equals_stream", len(imu) >= 3 * a.rate and matched >= len(imu) - 2,
         "%d RawIMU at %d Hz, %d stream sets, %d matched in order; unmatched %s" % (
             len(imu), a.rate, len(sets), matched, unmatched))


def check_zero_rate(c, nid):
    """Zero-rate trigger: the field bias stored (source 1 = zero-rate)."""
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


def restarted(c, nid, since, seconds):
    """A NodeStatus from nid with a fresh uptime, heard after `since`."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        c.spin(0.2)
        # uptime no older than the restart: not a NodeStatus from before it, read late
        if any(t > since and s == nid and up <= t - since + 2 for t, s, up in c.status):
            return True
    return False


def check_save_restart(c, a, nid, new):
    """Set, save, restart: still set, under the new node id; and after a power cycle."""
    c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=20))
    c.param(nid, name="uavcan.node_id", value=P.param.Value(integer_value=new))
    sv = c.call(P.param.ExecuteOpcode.Request(opcode=0), nid)
    t = time.monotonic()
    rs = c.call(P.RestartNode.Request(magic_number=0xACCE551B1E), nid)
    back = restarted(c, new, t, 20)
    rate = c.param(new, name="imu.rawimu_rate_hz") if back else None
    step("saved_set_after_restart", sv is not None and sv.ok and rs is not None and rs.ok and back
         and rate is not None and value_of(rate.value) == 20,
         "save %s restart %s node %s back %s rate %s" % (sv and sv.ok, rs and rs.ok, new, back,
                                                         rate and value_of(rate.value)))
    if a.restart_cmd:
        subprocess.run(a.restart_cmd, shell=True, check=False)
        c.spin(1.0)
        rate = c.param(new, name="imu.rawimu_rate_hz")
        step("saved_set_after_power_cycle", rate is not None and value_of(rate.value) == 20,
             "rate %s" % (rate and value_of(rate.value)))


def check_flash_beside(c, a, nid, rate):
    """DroneCAN and a UDS flash on the same bus at once: no RawIMU lost, the flash verified."""
    # Saved: the flash ends with an ECUReset, which reloads the settings.
    c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=rate))
    c.call(P.param.ExecuteOpcode.Request(opcode=0), nid)
    c.spin(0.5)
    c.imu.clear()
    errors = c.stack_errors
    proc = subprocess.Popen(a.flash_cmd, shell=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    while proc.poll() is None:
        c.spin_once(0.02)
    c.spin(0.5)
    out = proc.stdout.read().decode(errors="replace")
    imu = [x for x in c.imu if x[0] == nid]
    gaps = []
    lost = consecutive(imu, 1000000 // rate, gaps) + c.stack_errors - errors
    step("flash_beside_dronecan", proc.returncode == 0 and len(imu) > rate and lost == 0,
         "flash rc %s, %d RawIMU during it, %d lost %s; %s" % (
             proc.returncode, len(imu), lost, gaps, out.strip().splitlines()[-1:]))
    print("flash_beside: first %s last %s" % (
        [(x[1], x[2].timestamp.usec) for x in imu[:2]], [(x[1], x[2].timestamp.usec) for x in imu[-2:]]))


def bench_rawimu(c, a, nid):
    """The highest RawIMU rate the stack receives for 3 s without a lost transfer (transfer ids
    and timestamps consecutive, no transfer refused by the stack): imu.rawimu_rate_hz up to the
    sample rate, then the device replaying its session `speed` times faster (200 Hz * speed)."""
    best, speed_now = 0, 1
    for speed, rate in ((1, 25), (1, 50), (1, 100), (1, 200), (2, 200), (4, 200), (8, 200)):
        if speed != speed_now:
            subprocess.run(a.bench_cmd.format(speed=speed), shell=True, check=False)
            c.wait_node(lambda n: n == nid, 10)
            speed_now = speed
        c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=rate))
        c.spin(0.5)
        c.imu.clear()
        errors = c.stack_errors
        t0 = time.monotonic()
        c.spin(3.0)
        dt = time.monotonic() - t0
        imu = [x for x in c.imu if x[0] == nid]
        lost = consecutive(imu, 1000000 // rate) + c.stack_errors - errors
        hz = len(imu) / dt
        print("bench %d Hz (speed %d): %d RawIMU in %.2f s (%.0f Hz), %d lost" %
              (rate * speed, speed, len(imu), dt, hz, lost))
        if lost or len(imu) < rate * speed * dt * 0.8:
            break
        best = rate * speed
    print("BENCH dronecan_rawimu_max_rate_hz %d Hz" % best)
    if a.restart_cmd and speed_now != 1:
        subprocess.run(a.restart_cmd, shell=True, check=False)
    # Back to the test's rate; let the stack catch up with what the last step queued.
    c.param(nid, name="imu.rawimu_rate_hz", value=P.param.Value(integer_value=a.rate))
    c.spin(3.0)


def check_allocation(c, alloc_log, nid):
    """Node id 0 saved and restarted: the node must get its id from the stack's allocator."""
    c.param(nid, name="uavcan.node_id", value=P.param.Value(integer_value=0))
    sv = c.call(P.param.ExecuteOpcode.Request(opcode=0), nid)
    alloc_log.granted.clear()
    t = time.monotonic()
    rs = c.call(P.RestartNode.Request(magic_number=0xACCE551B1E), nid)
    got = None
    end = time.monotonic() + 40
    while got is None and time.monotonic() < end:
        c.spin(0.2)
        for g in alloc_log.granted:
            got = int(g.split("Allocated node ID ")[1].split()[0])
    back = got is not None and restarted(c, got, t, 10)
    step("dynamic_allocation", sv is not None and sv.ok and rs is not None and rs.ok and back,
         "save %s restart %s; allocator: %s; heard again: %s" % (sv and sv.ok, rs and rs.ok,
                                                                 alloc_log.granted, back))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--node", type=int, default=42, help="the device's fixed node id at start")
    ap.add_argument("--candump-log", required=True, help="candump -L of the bus, being written")
    ap.add_argument("--rate", type=int, default=25, choices=(25, 50, 100, 200),
                    help="RawIMU rate of the stream and flash checks (Hz)")
    ap.add_argument("--image", required=True)
    ap.add_argument("--secret-file", required=True)
    ap.add_argument("--flash-cmd", help="a UDS flash to run while RawIMU streams")
    ap.add_argument("--restart-cmd", help="restarts the device process (power cycle)")
    ap.add_argument("--bench-cmd", help="restarts the device at --speed {X}: RawIMU max rate")
    a = ap.parse_args()
    alloc_log = AllocLog()
    logging.getLogger("dronecan.app.dynamic_node_id").addHandler(alloc_log)
    logging.getLogger("dronecan.app.dynamic_node_id").setLevel(logging.INFO)
    c = Client(a.iface)

    nid = c.wait_node(lambda n: n == a.node, 20)
    step("discovered", nid == a.node, "node %s" % nid)
    if nid is None:
        return 1
    check_basics(c, a, nid)
    check_rawimu_stream(c, a, nid)
    check_zero_rate(c, nid)
    new = a.node + 1
    check_save_restart(c, a, nid, new)
    if a.flash_cmd:
        check_flash_beside(c, a, new, a.rate)
    if a.bench_cmd:
        bench_rawimu(c, a, new)
    check_allocation(c, alloc_log, new)
    print("transfers the stack refused (lost frames): %d" % c.stack_errors)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
