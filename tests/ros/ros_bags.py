#!/usr/bin/env python3
"""ROS bags for the reader tests, written and read back by the independent Python libraries
(rosbags for rosbag2 .db3, mcap + mcap-ros2-support for MCAP), and the cross-check of what
`strapcal import` made of them.

  ros_bags.py write db3  OUT_DIR SECONDS [--zero-stamps] [--big-endian] [--split] [--mcap-storage]
  ros_bags.py write mcap OUT.mcap SECONDS [--compression zstd|lz4|none] [--zero-stamps]
      /imu (sensor_msgs/msg/Imu, 200 Hz, header.stamp with jitter, receive time 1-3 ms later),
      /imu2 (a second Imu topic, 50 Hz), /imu_temp (sensor_msgs/msg/Temperature, 10 Hz, a ramp)
      and /chatter (std_msgs/msg/String). frame_id lengths vary so that every CDR alignment
      case occurs. --zero-stamps: every header.stamp of /imu is 0 (receive times are the time
      base). --big-endian: /imu is CDR big-endian (rosbags serializes it). --split: the .db3
      bag is two files. --mcap-storage: a rosbag2 directory with rosbags' MCAP storage plugin
      instead of SQLite3 (read back as a rosbag2 bag too). The content is deterministic.
  ros_bags.py write bag1 OUT.bag SECONDS [--compression none|bz2|lz4] [--zero-stamps]
      The same topics in a ROS 1 bag (format 2.0), written by rosbags (ROS 1 serialization).
  ros_bags.py check db3|mcap|bag1 BAG OURS.csv [--topic T] [--temp-topic T]
      Builds the session that host/src/importers/ros_import.hpp promises from the messages the Python
      library reads back, and compares it with the session CSV: sample count, t0, times
      (1e-9 s) and values (exact: float64 written shortest round-trip). Exit 1 on a difference.
  ros_bags.py bench-read db3|mcap BAG
      Decodes every /imu message with the Python library; prints "cpu_seconds <s> messages <n>".
"""
import math
import random
import sys
import time
from pathlib import Path


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def opt(args, name, default=None):
    return args[args.index(name) + 1] if name in args else default


T0_NS = 1_734_000_000_123_456_789


def plan(seconds, zero_stamps):
    """(topic, recv_ns, fields) in receive order."""
    rnd = random.Random(20261218)
    out = []
    n = int(seconds * 200)
    for i in range(n):
        stamp = T0_NS + i * 5_000_000 + rnd.randint(-200_000, 200_000)
        recv = stamp + rnd.randint(1_000_000, 3_000_000)
        w = [0.01 * math.sin(i * 0.01 + k) + rnd.gauss(0, 1e-3) for k in range(3)]
        a = [rnd.gauss(0, 0.02), rnd.gauss(0, 0.02), 9.80665 + rnd.gauss(0, 0.02)]
        out.append(("/imu", recv, dict(stamp=0 if zero_stamps else stamp, frame="imu" + "x" * (i % 7),
                                       w=w, a=a, cov=-1.0 if i % 2 else 0.0)))
        if i % 4 == 0:
            out.append(("/imu2", recv + 10, dict(stamp=stamp, frame="b", w=[1e-3, 2e-3, 3e-3],
                                                 a=[0.0, 0.0, 9.8], cov=0.0)))
        if i % 20 == 7:
            out.append(("/imu_temp", recv + 20, dict(stamp=stamp + 50, frame="t" * (i % 3),
                                                     temp=25.0 + 0.01 * i + rnd.gauss(0, 0.01))))
        if i % 50 == 3:
            out.append(("/chatter", recv + 30, dict(text="hello %d" % i)))
    out.sort(key=lambda m: m[1])
    return out


def ros_time(ns, Time):
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def write_db3(out, seconds, zero_stamps, big, split, mcap_storage=False):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_HUMBLE)
    Imu, Temp = ts.types["sensor_msgs/msg/Imu"], ts.types["sensor_msgs/msg/Temperature"]
    Header, Time = ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    Q, V3 = ts.types["geometry_msgs/msg/Quaternion"], ts.types["geometry_msgs/msg/Vector3"]
    String = ts.types["std_msgs/msg/String"]
    import numpy as np
    msgs = plan(seconds, zero_stamps)
    parts = [msgs] if not split else [msgs[: len(msgs) // 2], msgs[len(msgs) // 2:]]
    for k, part in enumerate(parts):
        d = Path(out) if not split else Path(out + "_part%d" % k)
        plugin = StoragePlugin.MCAP if mcap_storage else StoragePlugin.SQLITE3
        with Writer(d, version=8, storage_plugin=plugin) as w:
            conns = {}
            for topic, typ in [("/imu", "sensor_msgs/msg/Imu"), ("/imu2", "sensor_msgs/msg/Imu"),
                               ("/imu_temp", "sensor_msgs/msg/Temperature"),
                               ("/chatter", "std_msgs/msg/String")]:
                conns[topic] = w.add_connection(topic, typ, typestore=ts)
            for topic, recv, f in part:
                if topic == "/chatter":
                    raw = ts.serialize_cdr(String(data=f["text"]), "std_msgs/msg/String")
                elif topic == "/imu_temp":
                    m = Temp(header=Header(stamp=ros_time(f["stamp"], Time), frame_id=f["frame"]),
                             temperature=f["temp"], variance=0.01)
                    raw = ts.serialize_cdr(m, "sensor_msgs/msg/Temperature")
                else:
                    cov = np.full(9, f["cov"], dtype=np.float64)
                    m = Imu(header=Header(stamp=ros_time(f["stamp"], Time), frame_id=f["frame"]),
                            orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=cov,
                            angular_velocity=V3(x=f["w"][0], y=f["w"][1], z=f["w"][2]),
                            angular_velocity_covariance=np.zeros(9),
                            linear_acceleration=V3(x=f["a"][0], y=f["a"][1], z=f["a"][2]),
                            linear_acceleration_covariance=np.zeros(9))
                    raw = ts.serialize_cdr(m, "sensor_msgs/msg/Imu",
                                           little_endian=not (big and topic == "/imu"))
                w.write(conns[topic], recv, raw)
    if split:
        # One rosbag2 directory with both storage files, its metadata.yaml listing both (as
        # rosbag2 writes a split bag: files, relative_file_paths, the counts summed).
        import shutil
        from ruamel.yaml import YAML
        yaml = YAML()
        d = Path(out)
        d.mkdir()
        metas = []
        for k in range(2):
            src = Path(out + "_part%d" % k)
            metas.append(yaml.load((src / "metadata.yaml").read_text()))
            shutil.copy(next(src.glob("*.db3")), d / ("bag_%d.db3" % k))
            shutil.rmtree(src)
        m = metas[0]["rosbag2_bagfile_information"]
        m1 = metas[1]["rosbag2_bagfile_information"]
        m["relative_file_paths"] = ["bag_0.db3", "bag_1.db3"]
        m["files"] = m["files"] + m1["files"]
        m["files"][0]["path"], m["files"][1]["path"] = "bag_0.db3", "bag_1.db3"
        m["message_count"] += m1["message_count"]
        end = m1["starting_time"]["nanoseconds_since_epoch"] + m1["duration"]["nanoseconds"]
        m["duration"]["nanoseconds"] = end - m["starting_time"]["nanoseconds_since_epoch"]
        for a, b in zip(m["topics_with_message_count"], m1["topics_with_message_count"]):
            a["message_count"] += b["message_count"]
        with open(d / "metadata.yaml", "w") as f:
            yaml.dump(metas[0], f)


MSGDEF = {
    "sensor_msgs/msg/Imu": """std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
""",
    "sensor_msgs/msg/Temperature": """std_msgs/Header header
float64 temperature
float64 variance
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
""",
    "std_msgs/msg/String": "string data\n",
}


def write_bag1(out, seconds, zero_stamps, compression):
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore
    import numpy as np
    ts = get_typestore(Stores.ROS1_NOETIC)
    Imu, Temp = ts.types["sensor_msgs/msg/Imu"], ts.types["sensor_msgs/msg/Temperature"]
    Header, Time = ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    Q, V3 = ts.types["geometry_msgs/msg/Quaternion"], ts.types["geometry_msgs/msg/Vector3"]
    String = ts.types["std_msgs/msg/String"]
    w = Writer(Path(out))
    if compression != "none":
        w.set_compression({"bz2": Writer.CompressionFormat.BZ2,
                           "lz4": Writer.CompressionFormat.LZ4}[compression])
    w.chunk_threshold = 64 * 1024
    with w:
        conns = {}
        for topic, typ in [("/imu", "sensor_msgs/msg/Imu"), ("/imu2", "sensor_msgs/msg/Imu"),
                           ("/imu_temp", "sensor_msgs/msg/Temperature"),
                           ("/chatter", "std_msgs/msg/String")]:
            conns[topic] = w.add_connection(topic, typ, typestore=ts)
        for seq, (topic, recv, f) in enumerate(plan(seconds, zero_stamps)):
            if topic == "/chatter":
                raw = ts.serialize_ros1(String(data=f["text"]), "std_msgs/msg/String")
            else:
                hdr = Header(seq=seq, stamp=ros_time(f["stamp"], Time), frame_id=f["frame"])
                if topic == "/imu_temp":
                    raw = ts.serialize_ros1(Temp(header=hdr, temperature=f["temp"], variance=0.01),
                                            "sensor_msgs/msg/Temperature")
                else:
                    m = Imu(header=hdr, orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0),
                            orientation_covariance=np.full(9, f["cov"], dtype=np.float64),
                            angular_velocity=V3(x=f["w"][0], y=f["w"][1], z=f["w"][2]),
                            angular_velocity_covariance=np.zeros(9),
                            linear_acceleration=V3(x=f["a"][0], y=f["a"][1], z=f["a"][2]),
                            linear_acceleration_covariance=np.zeros(9))
                    raw = ts.serialize_ros1(m, "sensor_msgs/msg/Imu")
            w.write(conns[topic], recv, raw)


def write_mcap(out, seconds, zero_stamps, compression):
    from mcap.writer import CompressionType
    from mcap_ros2.writer import Writer
    comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
            "none": CompressionType.NONE}[compression]
    msgs = plan(seconds, zero_stamps)
    with open(out, "wb") as fo:
        w = Writer(fo, compression=comp, chunk_size=256 * 1024)
        schemas = {t: w.register_msgdef(t, d) for t, d in MSGDEF.items()}
        types = {"/imu": "sensor_msgs/msg/Imu", "/imu2": "sensor_msgs/msg/Imu",
                 "/imu_temp": "sensor_msgs/msg/Temperature", "/chatter": "std_msgs/msg/String"}
        for topic, recv, f in msgs:
            typ = types[topic]
            if topic == "/chatter":
                m = {"data": f["text"]}
            else:
                hdr = {"stamp": {"sec": f["stamp"] // 10**9, "nanosec": f["stamp"] % 10**9},
                       "frame_id": f["frame"]}
                if topic == "/imu_temp":
                    m = {"header": hdr, "temperature": f["temp"], "variance": 0.01}
                else:
                    m = {"header": hdr, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                         "orientation_covariance": [f["cov"]] * 9,
                         "angular_velocity": dict(zip("xyz", f["w"])),
                         "angular_velocity_covariance": [0.0] * 9,
                         "linear_acceleration": dict(zip("xyz", f["a"])),
                         "linear_acceleration_covariance": [0.0] * 9}
            w.write_message(topic, schemas[typ], m, log_time=recv, publish_time=recv)
        w.finish()


def read_back(kind, bag, topics):
    """{topic: [(stamp_ns, recv_ns, msg)]} in receive order, decoded by the library."""
    out = {t: [] for t in topics}
    if kind in ("db3", "bag1"):
        from rosbags.typesys import Stores, get_typestore
        if kind == "db3":
            from rosbags.rosbag2 import Reader
            ts = get_typestore(Stores.ROS2_HUMBLE)
        else:
            from rosbags.rosbag1 import Reader
            ts = get_typestore(Stores.ROS1_NOETIC)
        with Reader(bag) as r:
            conns = [c for c in r.connections if c.topic in topics]
            for c, recv, raw in r.messages(connections=conns):
                m = (ts.deserialize_cdr if kind == "db3" else ts.deserialize_ros1)(raw, c.msgtype)
                st = m.header.stamp
                out[c.topic].append((st.sec * 10**9 + st.nanosec, recv, m))
    else:
        from mcap_ros2.reader import read_ros2_messages
        with open(bag, "rb") as f:
            for d in read_ros2_messages(f, topics=topics):
                st = d.ros_msg.header.stamp
                out[d.channel.topic].append((st.sec * 10**9 + st.nanosec, d.log_time_ns,
                                             d.ros_msg))
    for t in out:
        out[t].sort(key=lambda x: x[1])  # stable: receive order, as the reader documents
    return out


def read_ours(path):
    names, rows, t0 = None, [], None
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                if line.startswith("# t0_s"):
                    t0 = float(line.split("=")[1])
                continue
            if names is None:
                names = line.strip().split(",")
                continue
            rows.append([float(v) for v in line.split(",")])
    return names, rows, t0


def check(kind, bag, ours, args):
    topic = opt(args, "--topic", "/imu")
    temp_topic = opt(args, "--temp-topic")
    msgs = read_back(kind, bag, [topic] + ([temp_topic] if temp_topic else []))
    imu = msgs[topic]
    recv = all(s == 0 for s, _, _ in imu)
    tb = [(r if recv else s) for s, r, _ in imu]
    expect = []
    temps = msgs.get(temp_topic, []) if temp_topic else []
    t_recv = temp_topic and (recv or all(s == 0 for s, _, _ in temps))
    j = 0
    for (s, r, m), t in zip(imu, tb):
        row = [t, m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z,
               m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]
        if temp_topic:
            key = r if t_recv else s
            while j < len(temps) and (temps[j][1] if t_recv else temps[j][0]) <= key:
                j += 1
            if j == 0:
                continue
            row.append(temps[j - 1][2].temperature)
        expect.append(row)
    names, rows, t0 = read_ours(ours)
    want_names = ["t_s", "acc_x_mps2", "acc_y_mps2", "acc_z_mps2", "gyr_x_rad_s", "gyr_y_rad_s",
                  "gyr_z_rad_s"] + (["temp_degc"] if temp_topic else [])
    if names != want_names:
        fail("columns %s, expected %s" % (names, want_names))
    if len(rows) != len(expect):
        fail("%d samples, the reference gives %d" % (len(rows), len(expect)))
    first = expect[0][0]
    if t0 is None or abs(t0 - first * 1e-9) > 1e-6:
        fail("t0_s %r, the reference %.9f" % (t0, first * 1e-9))
    for i, (a, b) in enumerate(zip(rows, expect)):
        if abs(a[0] - (b[0] - first) * 1e-9) > 1e-9:
            fail("sample %d: t %.9f s, the reference %.9f s" % (i, a[0], (b[0] - first) * 1e-9))
        for k in range(1, len(b)):
            if a[k] != b[k]:
                fail("sample %d column %s: %r, the reference %r" % (i, names[k], a[k], b[k]))
    print("ok: %s %s: %d samples%s, time base %s" % (kind, topic, len(rows),
          " with temperature from " + temp_topic if temp_topic else "",
          "receive time" if recv else "header.stamp"))


def bench_read(kind, bag):
    t = time.process_time()
    n = len(read_back(kind, bag, ["/imu"])["/imu"])
    print("cpu_seconds %.6f messages %d" % (time.process_time() - t, n))


def main():
    a = sys.argv[1:]
    if a[0] == "write":
        zero = "--zero-stamps" in a
        if a[1] == "db3":
            write_db3(a[2], float(a[3]), zero, "--big-endian" in a, "--split" in a,
                      "--mcap-storage" in a)
        elif a[1] == "bag1":
            write_bag1(a[2], float(a[3]), zero, opt(a, "--compression", "none"))
        else:
            write_mcap(a[2], float(a[3]), zero, opt(a, "--compression", "zstd"))
    elif a[0] == "check":
        check(a[1], a[2], a[3], a[4:])
    elif a[0] == "bench-read":
        bench_read(a[1], a[2])
    else:
        fail("usage: see the docstring")


if __name__ == "__main__":
    main()
