#!/usr/bin/env python3
"""Writers of valid autopilot logs for the reader tests and benchmarks (Python standard library
only, so that the logs exist without PyPI).

  gen_logs.py ulog OUT MB [--appended] [--dropouts]
      PX4 ULog: sensor_gyro and sensor_accel instances 0 and 1 at 1 kHz (accel 300 us after the
      gyro, so the pairing interpolates), with device ids and a temperature ramp; the formats
      carry padding fields (the trailing one is left out of DATA, as PX4 does) and an extra
      topic with a nested format; INFO, INFO_MULTIPLE, PARAMETER, LOGGING and SYNC messages.
      --dropouts: a DROPOUT of 50 ms every 2000 gyro samples (and no data in it).
      --appended: the first part stops inside a DATA message; the rest is appended data
      (flag bits DATA_APPENDED, appended_offsets[0]); it subscribes again with new msg_ids.
  gen_logs.py df OUT MB [--isb]
      ArduPilot DataFlash: IMU records with an instance field I (instances 0 and 1, 1 kHz, T),
      PARM and MSG records; --isb adds ISBH/ISBD batch samples of instance 0 (gyro and accel).
The content is deterministic (fixed seed), the size at least MB * 1e6 bytes.
"""
import math
import random
import struct
import sys

SYNC = bytes([0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12])


def umsg(t, payload):
    return struct.pack("<HB", len(payload), ord(t)) + payload


def ulog(out, mb, appended, dropouts):
    rnd = random.Random(20261217)
    head = b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 1000)
    parts = [head]
    flags_at = len(head)
    parts.append(umsg("B", bytes(8) + bytes(8) + bytes(24)))  # patched for --appended
    fmts = [
        "sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
        "float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;"
        "uint8_t samples;uint8_t[4] _padding0;",
        "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
        "float y;float z;float temperature;uint32_t error_count;uint8_t samples;"
        "uint8_t[3] _padding0;",
        "esc_report:uint32_t esc_rpm;float esc_voltage;uint8_t esc_state;uint8_t[3] _padding0;",
        "esc_status:uint64_t timestamp;esc_report[2] esc;uint8_t esc_count;uint8_t[7] _padding0;",
    ]
    for f in fmts:
        parts.append(umsg("F", f.encode()))
    def info(key, val):
        k = key.encode()
        return umsg("I", bytes([len(k)]) + k + val)
    parts.append(info("char[13] sys_name", b"PX4_GENERATED"))
    parts.append(info("char[6] ver_hw", b"GENV01"))
    k = b"char[10] perf_top"
    parts.append(umsg("M", bytes([0, len(k)]) + k + b"0123456789"))
    k = b"float MC_ROLL_P"
    parts.append(umsg("P", bytes([len(k)]) + k + struct.pack("<f", 6.5)))
    subs = [(0, 0, "sensor_gyro"), (1, 0, "sensor_accel"), (2, 1, "sensor_gyro"),
            (3, 1, "sensor_accel"), (4, 0, "esc_status")]
    for mid, multi, name in subs:
        parts.append(umsg("A", struct.pack("<BH", multi, mid) + name.encode()))
    parts.append(umsg("L", struct.pack("<BQ", ord("6"), 1000) + b"logging started"))
    size = sum(len(p) for p in parts)
    target = int(mb * 1e6)
    i = 0
    t = 1_000_000
    cut_done = not appended
    app_offset = 0
    base = 0  # msg_id of the first subscription (the appended part subscribes again)
    pack_g = struct.Struct("<HQQIffffIB").pack  # trailing 3 padding bytes left out
    pack_a = struct.Struct("<HQQIffffI3BB").pack  # trailing 4 padding bytes left out
    while size < target or not cut_done:
        chunk = []
        for _ in range(1000):
            i += 1
            t += 1000 + rnd.randint(-100, 100)
            if dropouts and i % 2000 == 0:
                chunk.append(umsg("O", struct.pack("<H", 50)))
                t += 50_000
            temp0 = 35.0 + 10.0 * math.sin(i * 1e-6)
            for inst in (0, 1):
                w = 0.01 * math.sin(i * 1e-3 + inst)
                g = pack_g(base + 2 * inst, t + 200, t, 0x240010 + inst * 0x100,
                           w + rnd.gauss(0, 1e-3), -w + rnd.gauss(0, 1e-3), 0.002 + rnd.gauss(0, 1e-3),
                           temp0 - 5 * inst, 0, 1)
                chunk.append(umsg("D", g))
                a = pack_a(base + 2 * inst + 1, t + 500, t + 300, 0x2A0010 + inst * 0x100,
                           0.1 + rnd.gauss(0, 0.01), -0.2 + rnd.gauss(0, 0.01), -9.8 + rnd.gauss(0, 0.01),
                           temp0 - 5 * inst + 0.5, 0, 0, 0, 0, 1)
                chunk.append(umsg("D", a))
            if i % 100 == 0:
                chunk.append(umsg("D", struct.pack("<HQIfB3xIfB3xB", base + 4, t, 1200, 15.1, 3,
                                                  1300, 15.2, 3, 2)))  # trailing padding left out
            if i % 5000 == 0:
                chunk.append(umsg("S", SYNC))
        blob = b"".join(chunk)
        parts.append(blob)
        size += len(blob)
        if not cut_done and size >= target // 2:
            # The logger stops inside a message: half of a DATA message, then appended data.
            half = umsg("D", pack_g(0, t + 1, t + 1, 0, 0, 0, 0, 0, 0, 0))[:20]
            parts.append(half)
            size += len(half)
            app_offset = size
            parts.append(umsg("L", struct.pack("<BQ", ord("6"), t) + b"appended"))
            size += len(parts[-1])
            # pyulog (the reference) ends the subscriptions at an appended offset, so the
            # appended part subscribes again, with new msg_ids (valid for either reading).
            base = 10
            for mid, multi, name in subs:
                parts.append(umsg("A", struct.pack("<BH", multi, base + mid) + name.encode()))
                size += len(parts[-1])
            cut_done = True
    data = bytearray(b"".join(parts))
    if appended:
        struct.pack_into("<B", data, flags_at + 3 + 8, 1)
        struct.pack_into("<Q", data, flags_at + 3 + 16, app_offset)
    with open(out, "wb") as f:
        f.write(data)


def dfmt(tid, length, name, fmt, labels):
    return bytes([0xA3, 0x95, 128]) + struct.pack("<BB4s16s64s", tid, length, name.encode(),
                                                   fmt.encode(), labels.encode())


def df(out, mb, isb):
    rnd = random.Random(20261218)
    parts = [dfmt(128, 89, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns")]
    imu_fmt = "QBffffffIIfBBHH"
    imu_len = 3 + struct.calcsize("<" + imu_fmt)
    parts.append(dfmt(130, imu_len, "IMU", imu_fmt,
                      "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz"))
    parts.append(dfmt(64, 3 + 8 + 16 + 4, "PARM", "QNf", "TimeUS,Name,Value"))
    parts.append(dfmt(91, 3 + 8 + 64, "MSG", "QZ", "TimeUS,Message"))
    parts.append(dfmt(140, 3 + struct.calcsize("<QHBBHHQf"), "ISBH", "QHBBHHQf",
                      "TimeUS,N,type,instance,mul,smp_cnt,SampleUS,smp_rate"))
    parts.append(dfmt(141, 3 + struct.calcsize("<QHH32h32h32h"), "ISBD", "QHHaaa",
                      "TimeUS,N,seqno,x,y,z"))
    parts.append(bytes([0xA3, 0x95, 64]) + struct.pack("<Q16sf", 1000, b"INS_GYR_CAL", 1.0))
    parts.append(bytes([0xA3, 0x95, 91]) + struct.pack("<Q64s", 1000, b"ArduCopter generated"))
    pimu = struct.Struct("<3sQBffffffIIfBBHH").pack
    hdr = bytes([0xA3, 0x95, 130])
    size = sum(len(p) for p in parts)
    target = int(mb * 1e6)
    i = 0
    t = 2_000_000
    nisb = 0
    while size < target:
        chunk = []
        for _ in range(1000):
            i += 1
            t += 1000 + rnd.randint(-100, 100)
            temp0 = 40.0 + 5.0 * math.sin(i * 1e-6)
            for inst in (0, 1):
                w = 0.01 * math.sin(i * 1e-3 + inst)
                chunk.append(pimu(hdr, t, inst, w + rnd.gauss(0, 1e-3), -w, 0.003,
                                  0.1 + rnd.gauss(0, 0.01), -0.2, -9.81 + rnd.gauss(0, 0.01),
                                  0, 0, temp0 - 3 * inst, 1, 1, 1000, 1000))
            if isb and i % 64 == 0:
                # 64 samples at 2 kHz for gyro and accel of instance 0, two ISBD of 32 each
                for typ, mul in ((0, 1000), (1, 10000)):
                    nisb += 1
                    start = t - 32000
                    chunk.append(bytes([0xA3, 0x95, 140]) +
                                 struct.pack("<QHBBHHQf", t, nisb & 0xFFFF, typ, 0, mul, 64,
                                             start, 2000.0))
                    for sq in range(2):
                        xs = [int(rnd.gauss(0, 200)) + (-9810 if typ == 0 else 0) for _ in range(96)]
                        chunk.append(bytes([0xA3, 0x95, 141]) +
                                     struct.pack("<QHH96h", t, nisb & 0xFFFF, sq, *xs))
        blob = b"".join(chunk)
        parts.append(blob)
        size += len(blob)
    with open(out, "wb") as f:
        f.write(b"".join(parts))


def main():
    a = sys.argv[1:]
    if len(a) < 3:
        sys.exit(__doc__)
    kind, out, mb = a[0], a[1], float(a[2])
    if kind == "ulog":
        ulog(out, mb, "--appended" in a, "--dropouts" in a)
    elif kind == "df":
        df(out, mb, "--isb" in a)
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
