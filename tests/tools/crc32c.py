#!/usr/bin/env python3
"""Independent bit-serial CRC-32C (Castagnoli, reflected 0x82F63B78) for cross-checking the C
table-driven implementation: crc32c.py FILE [START END] prints the CRC of bytes START..END."""
import sys


def crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


if __name__ == "__main__":
    if len(sys.argv) == 1:
        assert crc32c(b"123456789") == 0xE3069283
        print("ok")
        sys.exit(0)
    blob = open(sys.argv[1], "rb").read()
    start = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    end = int(sys.argv[3]) if len(sys.argv) > 3 else len(blob)
    print("0x%08x" % crc32c(blob[start:end]))
