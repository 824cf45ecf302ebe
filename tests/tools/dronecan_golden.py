#!/usr/bin/env python3
"""Golden vectors of the firmware's DroneCAN serialisation, made by the Python DroneCAN stack.

Writes tests/data/dronecan_golden.txt (committed); tests/unit/test_dronecan.cpp builds the same
messages with the firmware code (firmware/core/src/dronecan*.c) and compares byte for byte.
The inputs of every case are written here and, identically, in the C++ test.
Usage: python dronecan_golden.py OUT   (needs `pip install dronecan`, e.g. in a venv)
"""
import random
import struct
import sys

import dronecan
from dronecan import transport

uavcan = dronecan.uavcan
P = uavcan.protocol


def payload(obj):
    return bytes(transport.Transfer(payload=obj).payload)


def frames(obj, **kw):
    t = transport.Transfer(payload=obj, **kw)
    return " ".join("%08X:%s" % (f.message_id, f.bytes.hex()) for f in t.to_frames())


def f32(x):
    return struct.unpack("<I", struct.pack("<f", x))[0]


def node_status():
    return P.NodeStatus(uptime_sec=123456, health=1, mode=2, sub_mode=0, vendor_specific_status_code=0xBEEF)


def node_info():
    r = P.GetNodeInfo.Response()
    r.status = P.NodeStatus(uptime_sec=77, health=0, mode=0, sub_mode=0, vendor_specific_status_code=0x0103)
    r.software_version.major = 0
    r.software_version.minor = 1
    r.software_version.optional_field_flags = 2
    r.software_version.vcs_commit = 0
    r.software_version.image_crc = 0x89ABCDEF
    r.hardware_version.major = 1
    r.hardware_version.minor = 0
    r.hardware_version.unique_id = list(range(16))
    r.name = "org.strapcal.imu"
    return r


def getset_resps():
    V, N = P.param.Value, P.param.NumericValue
    out = []
    r = P.param.GetSet.Response(name="uavcan.node_id")
    r.value, r.default_value = V(integer_value=42), V(integer_value=0)
    r.min_value, r.max_value = N(integer_value=0), N(integer_value=125)
    out.append(("getset_resp_int", r))
    r = P.param.GetSet.Response(name="field.bias_x_rad_s")
    r.value = V(real_value=-1234567 / 2.0**22)
    out.append(("getset_resp_real", r))
    r = P.param.GetSet.Response(name="image.serial")
    r.value = V(string_value="SN-0001")
    out.append(("getset_resp_string", r))
    r = P.param.GetSet.Response(name="field.zero_rate")
    r.value, r.default_value = V(boolean_value=1), V(boolean_value=0)
    out.append(("getset_resp_bool", r))
    out.append(("getset_resp_empty", P.param.GetSet.Response()))
    return out


def getset_reqs():
    V = P.param.Value
    return [("getset_req_int", P.param.GetSet.Request(index=3, value=V(integer_value=-5), name="x")),
            ("getset_req_string", P.param.GetSet.Request(index=8191, value=V(string_value="abc"), name="")),
            ("getset_req_empty", P.param.GetSet.Request(index=12)),
            ("getset_req_real", P.param.GetSet.Request(index=1, value=V(real_value=0.5), name="imu.rawimu_rate_hz"))]


RAW_RATE_Q22 = [12345, -98765, 100]
RAW_ACC_Q20 = [10283010, -5, 3 * 1048576]
RAW_RATE_SUM = [123456789, -1, 255]
RAW_ACC_SUM = [2056602000, -7000000, 0]
RAW_HZ = 200


def rawimu():
    m = uavcan.equipment.ahrs.RawIMU()
    m.timestamp.usec = 1234567890
    m.integration_interval = 1.0 / RAW_HZ
    m.rate_gyro_latest = [q / 2.0**22 for q in RAW_RATE_Q22]
    m.accelerometer_latest = [q / 2.0**20 for q in RAW_ACC_Q20]
    m.rate_gyro_integral = [s / 2.0**22 / RAW_HZ for s in RAW_RATE_SUM]
    m.accelerometer_integral = [s / 2.0**20 / RAW_HZ for s in RAW_ACC_SUM]
    return m


def main():
    lines = ["# DroneCAN golden vectors, made by the Python stack dronecan %s with"
             " tests/tools/dronecan_golden.py; checked by tests/unit/test_dronecan.cpp" % dronecan.__version__]
    lines.append("node_status %s" % payload(node_status()).hex())
    lines.append("node_status_frames %s" % frames(node_status(), transfer_id=5, source_node_id=42, transfer_priority=16))
    lines.append("node_info %s" % payload(node_info()).hex())
    lines.append("node_info_frames %s" % frames(node_info(), transfer_id=7, source_node_id=42, dest_node_id=100,
                                               transfer_priority=24, service_not_message=True,
                                               request_not_response=False))
    for name, r in getset_resps():
        lines.append("%s %s" % (name, payload(r).hex()))
    for name, r in getset_reqs():
        lines.append("%s %s" % (name, payload(r).hex()))
    lines.append("rawimu %s" % payload(rawimu()).hex())
    lines.append("rawimu_frames %s" % frames(rawimu(), transfer_id=31, source_node_id=42, transfer_priority=8))
    lines.append("opcode_resp %s" % payload(P.param.ExecuteOpcode.Response(argument=0, ok=1)).hex())
    lines.append("opcode_req %s" % payload(P.param.ExecuteOpcode.Request(opcode=1, argument=-3)).hex())
    lines.append("restart_req %s" % payload(P.RestartNode.Request(magic_number=0xACCE551B1E)).hex())
    lines.append("restart_resp %s" % payload(P.RestartNode.Response(ok=1)).hex())
    A = P.dynamic_node_id.Allocation
    lines.append("alloc_first %s" % payload(A(node_id=0, first_part_of_unique_id=1, unique_id=list(range(6)))).hex())
    lines.append("alloc_answer %s" % payload(A(node_id=125, first_part_of_unique_id=0, unique_id=list(range(16)))).hex())
    # Conversions: float16 of Q10.22 values (the subnormal range included), float32 of ratios.
    rnd = random.Random(29)
    qs = [0, 1, -1, 100, 255, 256, 4095, -4096, 1 << 22, -(1 << 22), 257 << 12, (1 << 31) - 1, -(1 << 31)]
    qs += [rnd.randint(-(1 << 31), (1 << 31) - 1) >> rnd.randint(0, 31) for _ in range(300)]
    for q in qs:
        lines.append("f16 %d %04x" % (q, transport.f16_from_f32(q / 2.0**22)))
    for _ in range(300):
        num = rnd.randint(-(1 << 40), 1 << 40) >> rnd.randint(0, 40)
        den = rnd.choice([1, 3, 100, 200, 400, 1000, 8000, rnd.randint(1, 1 << 20)])
        frac = rnd.choice([0, 20, 22])
        lines.append("f32 %d %d %d %08x" % (num, den, frac, f32(num / den / 2.0**frac)))
    with open(sys.argv[1], "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
