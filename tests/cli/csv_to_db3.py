#!/usr/bin/env python3
"""A session CSV (lsb columns, the simulator's weights in its comment) written as a rosbag2
directory: metadata.yaml and one .db3 file with sensor_msgs/msg/Imu messages in little-endian
CDR, by hand with the standard library only (no ROS, no PyPI), so that a test can run anywhere.
Usage: csv_to_db3.py SESSION.csv BAGDIR"""
import os
import re
import sqlite3
import struct
import sys


def imu_cdr(t_ns, acc, gyr):
    """sensor_msgs/msg/Imu, XCDR1 little-endian: header, orientation, its covariance,
    angular_velocity, its covariance, linear_acceleration, its covariance."""
    body = struct.pack("<iI", t_ns // 1_000_000_000, t_ns % 1_000_000_000)
    frame = b"imu\0"
    body += struct.pack("<I", len(frame)) + frame  # offset 16: 8-aligned for the doubles
    cov = [0.0] * 9
    cov_unknown = [-1.0] + [0.0] * 8
    body += struct.pack("<4d", 0, 0, 0, 1) + struct.pack("<9d", *cov_unknown)
    body += struct.pack("<3d", *gyr) + struct.pack("<9d", *cov)
    body += struct.pack("<3d", *acc) + struct.pack("<9d", *cov)
    return b"\x00\x01\x00\x00" + body


def main(csv_path, out_dir):
    wa = wg = None
    rows = []
    header = None
    with open(csv_path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("#"):
                m = re.search(r"acc weight ([0-9.eE+-]+) m/s\^2, gyr weight ([0-9.eE+-]+) rad/s", line)
                if m:
                    wa, wg = float(m.group(1)), float(m.group(2))
                continue
            if not line:
                continue
            if header is None:
                header = line.split(",")
                continue
            rows.append(dict(zip(header, (float(v) for v in line.split(",")))))
    if wa is None:
        sys.exit("no weights in the CSV's comment")
    os.makedirs(out_dir)
    db = sqlite3.connect(os.path.join(out_dir, os.path.basename(out_dir) + "_0.db3"))
    db.executescript(
        "CREATE TABLE topics (id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
        " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
        "CREATE TABLE messages (id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,"
        " timestamp INTEGER NOT NULL, data BLOB NOT NULL);")
    db.execute("INSERT INTO topics VALUES (1, '/imu/data', 'sensor_msgs/msg/Imu', 'cdr', '')")
    t0 = 1_700_000_000_000_000_000
    msgs = []
    for k, r in enumerate(rows):
        t = t0 + int(round(r["t_s"] * 1e9))
        acc = [r["acc_%s_lsb" % a] * wa for a in "xyz"]
        gyr = [r["gyr_%s_lsb" % a] * wg for a in "xyz"]
        msgs.append((k + 1, 1, t, imu_cdr(t, acc, gyr)))
    db.executemany("INSERT INTO messages VALUES (?, ?, ?, ?)", msgs)
    db.commit()
    with open(os.path.join(out_dir, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                "  message_count: %d\n" % len(msgs))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
