#!/usr/bin/env python3
"""Process CPU of `strapcal fit` as a user runs it (issue 30 item 1).

Usage: bench_fit_cpu.py STRAPCAL SOURCE_DIR [WORK_DIR]

Runs the built strapcal binary as a child process and takes user+sys CPU of the whole process
(start-up, reading, the fit, the report) from resource.getrusage(RUSAGE_CHILDREN), median of 3:

  BENCH fit_cpu_us_per_sample <x> us   CPU over samples, simulated 100 Hz multi-position sessions
                                       of 30-60 k samples (the default plan's poses repeated, made
                                       once with `strapcal simulate`), the mean over the sessions
  BENCH fit_cpu_seconds_small <x> s    mean over the five MPU-9150 sessions of
                                       tests/data/real/mikoff_mpu9150 (imported once with the
                                       line of tests/data/real/README.md, then the default fit)

One '#' line per session. The sessions are made (simulate, import) before any timing; a fit that
fails stops the bench with its exit status and stderr.
"""
import json
import os
import resource
import subprocess
import sys
import tempfile

RUNS = 3
MIKOFF_COLUMNS = "acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s"


def run(cmd, what):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stderr.write(f"bench_fit_cpu: {what} failed (exit {p.returncode}): {p.stderr.strip()}\n")
        sys.exit(1)
    return p.stdout


def child_cpu_s(cmd, what):
    """user+sys CPU of one child process (the difference of RUSAGE_CHILDREN around it)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    run(cmd, what)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def median_cpu_s(strapcal, csv, out_json):
    cmd = [strapcal, "fit", csv, "--out", out_json]
    t = sorted(child_cpu_s(cmd, "strapcal fit " + os.path.basename(csv)) for _ in range(RUNS))
    return t[RUNS // 2]


def samples_of(csv):
    with open(csv) as f:
        return sum(1 for line in f if line[:1].isdigit() or line[:1] == "-")


def make_plan(strapcal, work, name, repeat, rest_scale):
    """The default plan's initial rest, then its poses and motions `repeat` times, every later
    rest `rest_scale` times as long."""
    base = os.path.join(work, "plan_default.json")
    if not os.path.exists(base):
        run([strapcal, "simulate", "--plan", "default", "--out", os.devnull, "--save-plan", base,
             "-q"], "strapcal simulate --save-plan")
    with open(base) as f:
        plan = json.load(f)
    first, rest = plan["segments"][0], plan["segments"][1:]
    segs = [first]
    for _ in range(repeat):
        for s in rest:
            s = dict(s)
            if "rest_s" in s:
                s["rest_s"] *= rest_scale
            segs.append(s)
    plan["segments"] = segs
    plan["name"] = name
    path = os.path.join(work, name + ".json")
    with open(path, "w") as f:
        json.dump(plan, f)
    return path


# (name, repeats of the default plan's poses, later rests scaled by, seed)
SIM = [("poses_x4", 4, 1.0, 1), ("poses_x6", 6, 1.0, 2), ("long_rests_x5", 1, 5.0, 3)]


def main():
    if len(sys.argv) < 3:
        sys.stderr.write("usage: bench_fit_cpu.py STRAPCAL SOURCE_DIR [WORK_DIR]\n")
        return 1
    strapcal, src = os.path.abspath(sys.argv[1]), sys.argv[2]
    tmp = None
    if len(sys.argv) > 3:
        work = sys.argv[3]
        os.makedirs(work, exist_ok=True)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="bench_fit_cpu.")
        work = tmp.name
    out_json = os.path.join(work, "params.json")

    sims = []
    for name, repeat, scale, seed in SIM:
        plan = make_plan(strapcal, work, name, repeat, scale)
        csv = os.path.join(work, name + ".csv")
        run([strapcal, "simulate", "--plan", plan, "--seed", str(seed), "--rate", "100", "--out",
             csv, "-q"], "strapcal simulate " + name)
        sims.append((name, csv, samples_of(csv)))
    reals = []
    for i in range(5):
        log = os.path.join(src, "tests", "data", "real", "mikoff_mpu9150", f"imu{i}.log")
        csv = os.path.join(work, f"imu{i}.csv")
        run([strapcal, "import", log, "--out", csv, "--rate", "100", "--columns", MIKOFF_COLUMNS],
            "strapcal import imu%d.log" % i)
        reals.append((f"imu{i}", csv, samples_of(csv)))

    per_sample = []
    for name, csv, n in sims:
        t = median_cpu_s(strapcal, csv, out_json)
        per_sample.append(t / n * 1e6)
        print(f"# {name}: {n} samples at 100 Hz, {t:.4f} s CPU (median of {RUNS}), "
              f"{per_sample[-1]:.3f} us/sample")
    small = []
    for name, csv, n in reals:
        t = median_cpu_s(strapcal, csv, out_json)
        small.append(t)
        print(f"# mikoff_mpu9150/{name}: {n} samples, {t:.4f} s CPU (median of {RUNS}), "
              f"{t / n * 1e6:.3f} us/sample")
    print(f"BENCH fit_cpu_us_per_sample {sum(per_sample) / len(per_sample):.3f} us")
    print(f"BENCH fit_cpu_seconds_small {sum(small) / len(small):.4f} s")
    if tmp:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
