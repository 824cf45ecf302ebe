#!/usr/bin/env python3
"""Interop: a UDS client nobody here wrote (udsoncan + can-isotp from PyPI, the kernel's
CAN_ISOTP socket) against strapcal-device on vcan0.

Runs session control, SecurityAccess (the key computed here from the documented algorithm:
first 16 bytes of HMAC-SHA256(secret, seed), docs/protocol.md), reads of F18C, F195 and the
parameter image FD00, the zero-rate routine 0x0201 (results answer responsePending while the
window is measured), an invalid image write that must be refused with 0x31, and ECUReset.

--break key|did deliberately breaks the key algorithm or a DID, to show the test fails then.
Exit 0 only when every step behaved as specified; each step prints "STEP <name> ok|FAIL".
"""
import argparse
import hashlib
import hmac
import logging
import struct
import sys
import time

import isotp
import udsoncan
from udsoncan.client import Client
from udsoncan.connections import IsoTPSocketConnection
from udsoncan.exceptions import NegativeResponseException
from udsoncan.services import DiagnosticSessionControl, ECUReset, RoutineControl


class RawCodec(udsoncan.DidCodec):
    """Bytes as they are; length None = the rest of the response."""

    def __init__(self, length=None):
        self.length = length

    def encode(self, value):
        return bytes(value)

    def decode(self, payload):
        return bytes(payload)

    def __len__(self):
        if self.length is None:
            raise udsoncan.DidCodec.ReadAllRemainingData
        return self.length


failures = []
# SC_UDS_SA_POWERUP_DELAY_MS (firmware/core/include/sc/uds.h) in seconds.
POWERUP_DELAY_S = 10


def step(name, ok, detail=""):
    print("STEP %s %s %s" % (name, "ok" if ok else "FAIL", detail), flush=True)
    if not ok:
        failures.append(name)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--secret-file", required=True)
    ap.add_argument("--image", required=True, help="the image the device holds (to compare)")
    ap.add_argument("--break", dest="brk", choices=["key", "did"], default=None)
    a = ap.parse_args()
    secret = bytes.fromhex(open(a.secret_file).read().strip())
    expected_image = open(a.image, "rb").read()
    logging.basicConfig(level=logging.WARNING)

    def key_algo(level, seed, params):
        key = hmac.new(secret, bytes(seed), hashlib.sha256).digest()[:16]
        if a.brk == "key":
            key = bytes([key[0] ^ 1]) + key[1:]
        return key

    image_did = 0xFD00 if a.brk != "did" else 0xFD07
    addr = isotp.Address(isotp.AddressingMode.Normal_11bits, txid=0x7E0, rxid=0x7E8)
    conn = IsoTPSocketConnection(a.iface, addr, tpsock=isotp.socket(timeout=0.1))
    conn.tpsock.set_opts(txpad=0xCC)
    config = dict(udsoncan.configs.default_client_config)
    config["security_algo"] = key_algo
    config["data_identifiers"] = {0xF18C: RawCodec(16), 0xF195: RawCodec(), image_did: RawCodec()}
    config["request_timeout"] = 20
    # The server announces P2 = 50 ms; under QEMU/TCG the guest is slower than a real bus, so
    # the client uses its own, longer timings instead of the server's.
    config["use_server_timing"] = False
    config["p2_timeout"] = 1
    config["p2_star_timeout"] = 6
    with Client(conn, config=config) as client:
        try:
            client.change_session(DiagnosticSessionControl.Session.extendedDiagnosticSession)
            step("session_extended", True)
            try:
                client.unlock_security_access(1)
            except NegativeResponseException as e:
                if e.response.code != 0x37:
                    raise
                # requiredTimeDelayNotExpired: a device whose last session ended with a failed
                # key starts with the ISO 14229-1 power-up delay (10 s, docs/protocol.md). A
                # client waits it out, as a tester does, and opens the session again (the
                # server's S3 timer has ended it meanwhile).
                step("security_delay", True, "NRC 0x37: waiting %d s" % POWERUP_DELAY_S)
                time.sleep(POWERUP_DELAY_S + 1)
                client.change_session(DiagnosticSessionControl.Session.extendedDiagnosticSession)
                client.unlock_security_access(1)
            step("security_access", True)
        except NegativeResponseException as e:
            step("security_access", False, "NRC 0x%02x" % e.response.code)
            return 1
        r = client.read_data_by_identifier([0xF18C, 0xF195])
        serial = r.service_data.values[0xF18C].rstrip(b"\0").decode()
        fw = r.service_data.values[0xF195].decode()
        step("read_f18c_f195", fw.startswith("strapcal-fw") and len(serial) > 0,
             "serial=%r fw=%r" % (serial, fw))
        try:
            img = client.read_data_by_identifier_first(image_did)
            step("read_image", img == expected_image, "%d bytes" % len(img))
        except NegativeResponseException as e:
            step("read_image", False, "NRC 0x%02x" % e.response.code)
        # Zero-rate routine: latitude 45 deg in micro-degrees, 4 s window. Start answers at once;
        # results answer responsePending (0x78) while the window is measured (udsoncan waits).
        opt = struct.pack("<iH", 45000000, 4)
        client.start_routine(0x0201, data=opt)
        res = client.get_routine_result(0x0201)
        record = res.service_data.routine_status_record
        state = record[0] if record else None
        step("routine_pending_result", state in (3, 4), "state=%s (3 done, 4 rejected)" % state)
        bad = bytearray(expected_image)
        bad[40] ^= 0xFF  # corrupts a field, so the CRC no longer matches
        try:
            client.write_data_by_identifier(0xFD00 if a.brk != "did" else image_did, bytes(bad))
            step("invalid_write_refused", False, "accepted")
        except NegativeResponseException as e:
            step("invalid_write_refused", e.response.code == 0x31, "NRC 0x%02x" % e.response.code)
        except udsoncan.exceptions.ConfigError as e:
            step("invalid_write_refused", False, str(e))
        img2 = client.read_data_by_identifier_first(0xFD00)
        step("old_image_kept", img2 == expected_image)
        client.ecu_reset(ECUReset.ResetType.hardReset)
        step("ecu_reset", True)
    return 1 if failures else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as e:  # every unexpected error is a failure with its text
        print("STEP interop FAIL %s: %s" % (type(e).__name__, e), flush=True)
        sys.exit(1)
