#!/usr/bin/env python3
"""Frame-by-frame check of a `candump -L` capture of a flash over vcan0: only the request and
response identifiers appear (no stray traffic), every frame is 8 bytes (TX padding on both
sides), every first frame is answered by a flow control from the other side before its first
consecutive frame, consecutive frames count 1..15,0,... without gaps, and the reassembled
messages carry the UDS flow of a flash (session, seed/key, write of FD00, reads, reset)."""
import sys

REQ, RSP = 0x7E0, 0x7E8
frames = []
for line in open(sys.argv[1]):
    parts = line.split()
    if len(parts) < 3:
        continue
    ident, data = parts[2].split("#")
    frames.append((int(ident, 16), bytes.fromhex(data)))
errors = []
if not frames:
    errors.append("empty capture")
for i, (ident, data) in enumerate(frames):
    if ident not in (REQ, RSP):
        errors.append("frame %d: stray identifier 0x%X" % (i, ident))
    if len(data) != 8:
        errors.append("frame %d (0x%X): %d bytes, not padded to 8" % (i, ident, len(data)))

# Reassemble per direction; a flow control must come from the other side after each FF.
messages = []
state = {}  # ident -> [expected_len, buffer, next_sn, fc_seen]
fc_count = {REQ: 0, RSP: 0}
for i, (ident, data) in enumerate(frames):
    other = RSP if ident == REQ else REQ
    pci = data[0] >> 4
    if pci == 0:
        messages.append((ident, data[1:1 + (data[0] & 0xF)]))
    elif pci == 1:
        n = ((data[0] & 0xF) << 8) | data[1]
        state[ident] = [n, bytearray(data[2:8]), 1, False]
    elif pci == 2:
        st = state.get(ident)
        if st is None:
            errors.append("frame %d: consecutive frame without a first frame" % i)
            continue
        if not st[3]:
            errors.append("frame %d: consecutive frame before the peer's flow control" % i)
        if (data[0] & 0xF) != st[2]:
            errors.append("frame %d: sequence number %d, expected %d" % (i, data[0] & 0xF, st[2]))
        st[2] = (st[2] + 1) & 0xF
        st[1] += data[1:8]
        if len(st[1]) >= st[0]:
            messages.append((ident, bytes(st[1][:st[0]])))
            del state[ident]
    elif pci == 3:
        fc_count[ident] += 1
        if other in state:
            state[other][3] = True
        if (data[0] & 0xF) not in (0, 1, 2):
            errors.append("frame %d: bad flow status %d" % (i, data[0] & 0xF))
    else:
        errors.append("frame %d: bad PCI %x" % (i, pci))
if state:
    errors.append("unfinished multi-frame messages: %s" % list(state))

reqs = [m for ident, m in messages if ident == REQ]
rsps = [m for ident, m in messages if ident == RSP]
sids = [m[0] for m in reqs if m]
for want, what in ((0x10, "DiagnosticSessionControl"), (0x27, "SecurityAccess"),
                   (0x2E, "WriteDataByIdentifier"), (0x22, "ReadDataByIdentifier"),
                   (0x11, "ECUReset")):
    if want not in sids:
        errors.append("no %s request in the capture" % what)
writes = [m for m in reqs if m[:3] == b"\x2e\xfd\x00"]
# `strapcal image encode` writes image format version 2, 400 bytes (docs/image.md).
if not writes or len(writes[0]) != 3 + 400:
    errors.append("the image write is not one 403-byte message")
if not any(m[:1] == b"\x6e" for m in rsps):
    errors.append("no positive response to the write")
if fc_count[RSP] == 0:
    errors.append("the device never sent a flow control (it received no multi-frame message?)")
print("%d frames, %d messages (%d requests, %d responses), flow controls: tester %d, device %d"
      % (len(frames), len(messages), len(reqs), len(rsps), fc_count[REQ], fc_count[RSP]))
for e in errors:
    print("ERROR", e)
sys.exit(1 if errors else 0)
