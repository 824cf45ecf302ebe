#!/usr/bin/env python3
"""Inside the VM: flash strapcal-device over the simulator bus's I2C with SC_I2C_TRACE set,
so every register write and read `strapcal flash --port sim-i2c:` issues is logged; then replay
each transaction through the host's i2c-dev backend (vm_i2c_replay) onto i2c-stub and check it
byte by byte with i2cget (writes) and i2cset (reads: the stub is preloaded, the backend must
return exactly those bytes). Every transfer must be an I2C-block of <= 32 bytes.
Usage: i2c_check.py BUILD TMP I2CBUS DEVICE"""
import os
import subprocess
import sys
import time

build, tmp, bus, device = sys.argv[1:5]
tool = os.path.join(build, "host", "strapcal")
replay = os.path.join(build, "tests", "vm_i2c_replay")
sock = os.path.join(tmp, "i2c-sim.sock")
trace = os.path.join(tmp, "i2c.trace")
dev = subprocess.Popen([device, "--bus", "sim:" + sock, "--flash", os.path.join(tmp, "i2cflash.bin"),
                        "--secret-file", os.path.join(tmp, "key.hex"), "--stream", "off", "--quiet"])
time.sleep(0.5)
env = dict(os.environ, SC_I2C_TRACE=trace)
r = subprocess.run([tool, "flash", os.path.join(tmp, "p.bin"), "--port", "sim-i2c:" + sock,
                    "--key-file", os.path.join(tmp, "key.hex")], env=env)
dev.terminate()
dev.wait()
if r.returncode != 0:
    sys.exit("the flash over sim-i2c failed, no trace to replay")
lines = [l.split() for l in open(trace)]
print("%d transactions in the flash (%d writes, %d reads)" % (
    len(lines), sum(1 for l in lines if l[0] == "W"), sum(1 for l in lines if l[0] == "R")))
errors = 0
rep = subprocess.Popen([replay, "/dev/i2c-" + bus, "0x68", trace], stdin=subprocess.PIPE,
                       stdout=subprocess.PIPE, text=True)


def transact(k):
    rep.stdin.write("%d\n" % k)
    rep.stdin.flush()
    return rep.stdout.readline().strip()


def stub_bytes(reg, n):
    """The stub's registers reg..reg+n-1, read with i2cdump (byte mode, the range only)."""
    out = subprocess.run(["i2cdump", "-y", "-r", "0x%02x-0x%02x" % (reg, reg + n - 1), bus, "0x68",
                          "b"], check=True, capture_output=True, text=True).stdout
    vals = {}
    for line in out.splitlines()[1:]:
        if len(line) < 4 or line[2] != ":":
            continue
        row = int(line[:2], 16)
        for i in range(16):  # fixed columns: "RR: xx xx ..."; cells outside the range are blank
            cell = line[4 + 3 * i:6 + 3 * i]
            if len(cell) == 2 and cell.strip() == cell and cell != "XX":
                vals[row + i] = int(cell, 16)
    return bytes(vals.get(reg + i, 0x100 - 1) for i in range(n))


for k, l in enumerate(lines):
    reg = int(l[1], 16)
    data = bytes.fromhex(l[2] if l[0] == "W" else l[3])
    if len(data) > 32 or len(data) == 0:
        print("transaction %d: %d bytes is not an I2C-block transfer" % (k, len(data)))
        errors += 1
        continue
    if l[0] == "W":
        transact(k)
        got = stub_bytes(reg, len(data))
        if k < 3:  # spot-check the first writes byte by byte with i2cget too
            for i in range(len(data)):
                v = int(subprocess.run(["i2cget", "-y", bus, "0x68", hex(reg + i)], check=True,
                                       capture_output=True, text=True).stdout, 16)
                if v != data[i]:
                    print("transaction %d: i2cget 0x%02x = 0x%02x, expected 0x%02x" % (
                        k, reg + i, v, data[i]))
                    errors += 1
    else:
        subprocess.run(["i2cset", "-y", bus, "0x68", hex(reg)] + [hex(b) for b in data] + ["i"],
                       check=True)
        got = bytes.fromhex(transact(k))
    if got != data:
        print("transaction %d (%s reg 0x%02x): got %s, expected %s" % (
            k, l[0], reg, got.hex(), data.hex()))
        errors += 1
rep.stdin.close()
rep.wait()
print("%d transactions replayed onto i2c-stub, %d mismatches" % (len(lines), errors))
sys.exit(1 if errors else 0)
