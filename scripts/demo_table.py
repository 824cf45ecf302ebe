#!/usr/bin/env python3
"""Helpers of scripts/demo.sh.

  demo_table.py identity PARAMS.json OUT.json   the identity calibration with PARAMS' nominal
                                                count weights (to `strapcal check` a stream the
                                                device already compensated)
  demo_table.py table OUT_DIR                   the before/after table (text on stdout, and
                                                OUT_DIR/table.json for tests/e2e)
"""
import json
import math
import sys


def identity(src, dst):
    p = json.load(open(src))
    for tri, unit in (("accelerometer", "mps2"), ("gyroscope", "rad_s")):
        t = p[tri]
        t["bias_" + unit] = [[0.0] * 4 for _ in range(3)]
        t["m"] = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
        t["scale_tc"] = [[0.0, 0.0] for _ in range(3)]
    p["gyroscope"]["g_sens_rad_s_per_mps2"] = [[0.0] * 3 for _ in range(3)]
    p["gyroscope"]["field_bias_rad_s"] = [0.0] * 3
    for k in ("uncertainty", "fit", "warnings"):
        p.pop(k, None)
    json.dump(p, open(dst, "w"), indent=1)


def check_summary(path):
    """The summary block of `strapcal check`: {name: (before, after)}."""
    out = {}
    for line in open(path):
        for key in ("gravity magnitude rms", "gravity magnitude max", "gravity direction rms",
                    "gravity direction max"):
            if line.startswith(key):
                nums = line.split(",")[1].split()[1:3]
                out[key] = (float(nums[0]), float(nums[1]))
    if len(out) != 4:
        sys.exit("%s: no check summary found" % path)
    return out


def bias_error_over_temperature(truth, fit):
    """Largest bias error over the calibrated range, before (no calibration: the whole bias) and
    after (fitted minus true polynomial), per triad, in the triads' units."""
    t = fit["temperature"]
    tt = truth["temperature"]
    res = {}
    for tri, unit in (("accelerometer", "mps2"), ("gyroscope", "rad_s")):
        bt, bf = truth[tri]["bias_" + unit], fit[tri]["bias_" + unit]
        before = after = 0.0
        n = 64
        for s in range(n + 1):
            temp = t["t_min_degc"] + (t["t_max_degc"] - t["t_min_degc"]) * s / n
            for ax in range(3):
                vt = sum(c * (temp - tt["t_ref_degc"]) ** k for k, c in enumerate(bt[ax]))
                vf = sum(c * (temp - t["t_ref_degc"]) ** k for k, c in enumerate(bf[ax]))
                before = max(before, abs(vt))
                after = max(after, abs(vf - vt))
        res[tri] = (before, after)
    return res


def rest_noise(path, seconds=40.0):
    """Per-sample standard deviation of the compensated output during the initial rest."""
    cols, rows = None, []
    for line in open(path):
        if line.startswith("#"):
            continue
        if cols is None:
            cols = line.strip().split(",")
            continue
        v = [float(x) for x in line.split(",")]
        if rows and v[0] - rows[0][0] > seconds:
            break
        rows.append(v)
    sd = []
    for c in range(1, 7):
        xs = [r[c] for r in rows]
        m = sum(xs) / len(xs)
        sd.append(math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)))
    return sum(sd[:3]) / 3, sum(sd[3:]) / 3


def table(out):
    raw = check_summary(out + "/check-raw.log")
    dev = check_summary(out + "/check-device.log")
    fit = json.load(open(out + "/params.json"))
    truth = json.load(open(out + "/truth.json"))
    bias = bias_error_over_temperature(truth, fit)
    q = fit["fit"]["quantisation_error"]
    acc_noise, gyr_noise = rest_noise(out + "/recorded.csv")
    dph = 180 / math.pi * 3600
    rows = [
        ("gravity magnitude error, rms", raw["gravity magnitude rms"][0] * 1e3,
         dev["gravity magnitude rms"][1] * 1e3, "mm/s^2"),
        ("gravity magnitude error, max", raw["gravity magnitude max"][0] * 1e3,
         dev["gravity magnitude max"][1] * 1e3, "mm/s^2"),
        ("gravity direction error, rms", raw["gravity direction rms"][0],
         dev["gravity direction rms"][1], "deg"),
        ("gravity direction error, max", raw["gravity direction max"][0],
         dev["gravity direction max"][1], "deg"),
        ("acc bias error over temperature, max", bias["accelerometer"][0] / 9.80665 * 1e3,
         bias["accelerometer"][1] / 9.80665 * 1e3, "mg"),
        ("gyro bias error over temperature, max", bias["gyroscope"][0] * dph,
         bias["gyroscope"][1] * dph, "deg/h"),
    ]
    print("%-40s %12s %12s %8s  %s" % ("", "before", "after", "ratio", "unit"))
    for name, b, a, unit in rows:
        print("%-40s %12.4g %12.4g %7.0fx  %s" % (name, b, a, b / a if a else float("inf"), unit))
    qa, qg = q["acc_max_mps2"], q["gyr_max_rad_s"]
    print("%-40s %12.3g  = %.4f of the per-sample noise (%.3g m/s^2)" % (
        "fixed-point error, acc max (m/s^2)", qa, qa / acc_noise, acc_noise))
    print("%-40s %12.3g  = %.4f of the per-sample noise (%.3g rad/s)" % (
        "fixed-point error, gyro max (rad/s)", qg, qg / gyr_noise, gyr_noise))
    json.dump({
        "gravity_magnitude_rms_ratio": rows[0][1] / rows[0][2],
        "gravity_direction_rms_ratio": rows[2][1] / rows[2][2],
        "acc_bias_ratio": rows[4][1] / rows[4][2],
        "gyr_bias_ratio": rows[5][1] / rows[5][2],
        "quantisation_acc_over_noise": qa / acc_noise,
        "quantisation_gyr_over_noise": qg / gyr_noise,
        "rows": [{"name": r[0], "before": r[1], "after": r[2], "unit": r[3]} for r in rows],
    }, open(out + "/table.json", "w"), indent=1)


if __name__ == "__main__":
    if sys.argv[1] == "identity":
        identity(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "table":
        table(sys.argv[2])
    else:
        sys.exit(__doc__)
