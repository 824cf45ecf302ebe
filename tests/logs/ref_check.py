#!/usr/bin/env python3
"""Cross-check of strapcal's log readers against the independent Python readers pyulog (PX4
ULog) and pymavlink (ArduPilot DataFlash), and their benchmark side.

  ref_check.py ulog LOG OURS.csv [--instance N] [--topic sensor_combined]
  ref_check.py df   LOG OURS.csv [--instance N] [--topic ISBD]
      Builds the session the reader documentation (host/src/importers/log_import.hpp) promises from
      the reference reader's decoded messages, and compares it with the session CSV that
      `strapcal import` wrote: sample count, times (1e-9 s) and values (float32 exact, 1e-9
      relative after interpolation). Exit 1 with the first difference.
  ref_check.py bench-ulog LOG | bench-df LOG
      Reads the IMU data with the reference reader; prints "cpu_seconds <s>" (process CPU
      time, so that a loaded machine does not change the figure much).
"""
import sys
import time

import numpy as np


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def read_ours(path):
    names = None
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            if names is None:
                names = line.strip().split(",")
                continue
            rows.append([float(v) for v in line.split(",")])
    a = np.array(rows, dtype=np.float64)
    return {n: a[:, k] for k, n in enumerate(names)}


def opt(args, name, default=None):
    return args[args.index(name) + 1] if name in args else default


def pair(gt, g, gtemp, at, a, atemp):
    """Gyro time base, accel interpolated (log_import.hpp), in numpy."""
    max_span = 1.5 * np.median(np.diff(at.astype(np.float64)))
    keep = (gt >= at[0]) & (gt <= at[-1])
    j = np.searchsorted(at, gt, side="right") - 1
    j = np.clip(j, 0, len(at) - 1)
    exact = at[j] == gt
    j1 = np.minimum(j + 1, len(at) - 1)
    span = (at[j1].astype(np.float64) - at[j].astype(np.float64))
    keep &= exact | (span <= max_span)
    w = np.where(exact, 0.0, (gt.astype(np.float64) - at[j]) / np.where(span > 0, span, 1))
    acc = [np.where(exact, a[k][j], (1 - w) * a[k][j] + w * a[k][j1]) for k in range(3)]
    temp = None
    if gtemp is not None and np.all(np.isfinite(gtemp)):
        temp = gtemp.astype(np.float64)
    elif atemp is not None and np.all(np.isfinite(atemp)):
        temp = np.where(exact, atemp[j], (1 - w) * atemp[j] + w * atemp[j1])
    out = {"t": gt[keep]}
    for k, ax in enumerate("xyz"):
        out["acc_" + ax] = acc[k][keep]
        out["gyr_" + ax] = g[k][keep].astype(np.float64)
    if temp is not None:
        out["temp"] = temp[keep]
    return out


def compare(ref, ours, what):
    n = len(ref["t"])
    if len(ours["t_s"]) != n:
        fail("%s: %d samples, the reference gives %d" % (what, len(ours["t_s"]), n))
    t_ref = (ref["t"].astype(np.int64) - int(ref["t"][0])) * 1e-6
    d = np.abs(ours["t_s"] - t_ref)
    if d.max() > 1e-9:
        i = int(d.argmax())
        fail("%s: sample %d: t %.9f s, the reference %.9f s" % (what, i, ours["t_s"][i], t_ref[i]))
    cols = [("acc_" + a, "acc_%s_mps2" % a) for a in "xyz"] + \
           [("gyr_" + a, "gyr_%s_rad_s" % a) for a in "xyz"]
    if "temp" in ref:
        cols.append(("temp", "temp_degc"))
        if "temp_degc" not in ours:
            fail("%s: no temperature column, the reference has temperatures" % what)
    elif "temp_degc" in ours:
        fail("%s: a temperature column, the reference has none" % what)
    for r, o in cols:
        d = np.abs(ours[o] - ref[r])
        tol = 1e-9 * (1 + np.abs(ref[r]))
        if np.any(d > tol):
            i = int(np.argmax(d - tol))
            fail("%s: sample %d: %s = %r, the reference %r" % (what, i, o, ours[o][i], ref[r][i]))
    print("OK %s: %d samples, %.3f s, columns %s agree with the reference" %
          (what, n, t_ref[-1], ",".join(o for _, o in cols)))


def ulog_series(u, name, inst):
    """The data of a topic instance, the parts of an appended log concatenated in order."""
    parts = [d for d in u.data_list if d.name == name and d.multi_id == inst]
    if not parts:
        return None
    keys = parts[0].data.keys()
    return {k: np.concatenate([p.data[k] for p in parts]) for k in keys}


def ulog_check(args):
    from pyulog import ULog
    log, ours_csv = args[0], args[1]
    inst = int(opt(args, "--instance", 0))
    topic = opt(args, "--topic", "")
    u = ULog(log, ["sensor_accel", "sensor_gyro", "sensor_combined"])
    ours = read_ours(ours_csv)
    g = ulog_series(u, "sensor_gyro", inst)
    a = ulog_series(u, "sensor_accel", inst)
    if topic != "sensor_combined" and g is not None and a is not None:
        def tt(s):
            return s["timestamp_sample"] if "timestamp_sample" in s else s["timestamp"]
        ref = pair(tt(g), [g[k] for k in "xyz"], g.get("temperature"), tt(a),
                   [a[k] for k in "xyz"], a.get("temperature"))
        compare(ref, ours, "%s sensor_gyro/sensor_accel %d" % (log, inst))
    else:
        c = ulog_series(u, "sensor_combined", inst)
        ref = {"t": c["timestamp"]}
        for k, ax in enumerate("xyz"):
            ref["gyr_" + ax] = c["gyro_rad[%d]" % k].astype(np.float64)
            ref["acc_" + ax] = c["accelerometer_m_s2[%d]" % k].astype(np.float64)
        compare(ref, ours, "%s sensor_combined %d" % (log, inst))


def df_messages(log, types):
    from pymavlink import DFReader
    r = DFReader.DFReader_binary(log, zero_time_base=True)
    out = []
    while True:
        m = r.recv_match(type=types)
        if m is None:
            break
        out.append(m)
    return out


def df_check(args):
    log, ours_csv = args[0], args[1]
    inst = int(opt(args, "--instance", 0))
    topic = opt(args, "--topic", "IMU")
    ours = read_ours(ours_csv)
    if topic == "ISBD":
        hdr = {}
        smp = {0: ([], [[], [], []]), 1: ([], [[], [], []])}
        for m in df_messages(log, ["ISBH", "ISBD"]):
            if m.get_type() == "ISBH":
                hdr[m.N] = m
                continue
            h = hdr.get(m.N)
            if h is None or h.instance != inst:
                continue
            t, v = smp[h.type]
            for k in range(32):
                idx = 32 * m.seqno + k
                if h.smp_cnt and idx >= h.smp_cnt:
                    break
                t.append(h.SampleUS + int(round(idx * 1e6 / h.smp_rate)))
                for c, arr in enumerate((m.x, m.y, m.z)):
                    v[c].append(np.float32(arr[k] / h.mul))
        imu = [m for m in df_messages(log, ["IMU"]) if getattr(m, "I", 0) == inst]
        gt = np.array(smp[1][0], dtype=np.int64)
        gtemp = None
        if imu:
            it = np.array([m.TimeUS for m in imu], dtype=np.float64)
            iv = np.array([m.T for m in imu], dtype=np.float32).astype(np.float64)
            gtemp = np.interp(gt.astype(np.float64), it, iv).astype(np.float32)
        ref = pair(gt, [np.array(x, dtype=np.float32) for x in smp[1][1]], gtemp,
                   np.array(smp[0][0], dtype=np.int64),
                   [np.array(x, dtype=np.float32) for x in smp[0][1]], None)
        compare(ref, ours, "%s ISBD %d" % (log, inst))
        return
    ms = []
    for m in df_messages(log, ["IMU", "IMU2", "IMU3"]):
        i = getattr(m, "I", None)
        if i is None:
            i = {"IMU": 0, "IMU2": 1, "IMU3": 2}[m.get_type()]
        if i == inst:
            ms.append(m)
    ref = {"t": np.array([m.TimeUS for m in ms], dtype=np.int64)}
    for ax in "xyz":
        ref["gyr_" + ax] = np.array([getattr(m, "Gyr" + ax.upper()) for m in ms], dtype=np.float32).astype(np.float64)
        ref["acc_" + ax] = np.array([getattr(m, "Acc" + ax.upper()) for m in ms], dtype=np.float32).astype(np.float64)
    ref["temp"] = np.array([m.T for m in ms], dtype=np.float32).astype(np.float64)
    compare(ref, ours, "%s IMU instance %d" % (log, inst))


def main():
    a = sys.argv[1:]
    if not a:
        sys.exit(__doc__)
    if a[0] in ("ulog", "ulg"):
        ulog_check(a[1:])
    elif a[0] in ("df", "bin", "BIN"):
        df_check(a[1:])
    elif a[0] == "bench-ulog":
        from pyulog import ULog
        t = time.process_time()
        u = ULog(a[1], ["sensor_accel", "sensor_gyro"])
        n = sum(len(d.data["timestamp"]) for d in u.data_list)
        print("cpu_seconds %.6f messages %d" % (time.process_time() - t, n))
    elif a[0] == "bench-df":
        t = time.process_time()
        n = len(df_messages(a[1], ["IMU"]))
        print("cpu_seconds %.6f messages %d" % (time.process_time() - t, n))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
