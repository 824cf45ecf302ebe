#!/usr/bin/env bash
# strapcal image encode/decode: a JSON parameter set survives the image within quantisation,
# a damaged image is refused with the decoder's reason and a non-zero exit, and --help lists
# every subcommand.
set -euo pipefail
tool=$1 params=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$tool" --help | grep -q image
"$tool" image encode "$params" -o "$dir/p.bin"
[ "$(stat -c %s "$dir/p.bin")" = 400 ]
"$tool" image decode "$dir/p.bin" -o "$dir/back.json" 2> "$dir/dec.txt"
grep -q "image format version 2 (400 bytes)" "$dir/dec.txt" || { cat "$dir/dec.txt"; exit 1; }
"$tool" image encode "$dir/back.json" -o "$dir/p2.bin"
cmp "$dir/p.bin" "$dir/p2.bin"   # decode -> encode is exact
# The same set as a version 1 image (docs/image.md: bytes 0..299 of version 2 with the version 1
# header and CRC): decodes, says version 1, and re-encodes to version 2 with the same old terms.
python3 - "$dir/p.bin" "$dir/v1.bin" <<'PY'
import struct, sys
def crc32c(data):
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF
b = bytearray(open(sys.argv[1], 'rb').read()[:300])
b[4:8] = struct.pack('<HH', 1, 304)
open(sys.argv[2], 'wb').write(bytes(b) + struct.pack('<I', crc32c(b)))
PY
"$tool" image decode "$dir/v1.bin" -o "$dir/v1.json" 2> "$dir/dec1.txt"
grep -q "image format version 1 (304 bytes)" "$dir/dec1.txt" || { cat "$dir/dec1.txt"; exit 1; }
python3 - "$dir/v1.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["image_format_version"] == 1, j["image_format_version"]
assert j["accelerometer"]["k2_s2_per_m"] == [0, 0, 0], j["accelerometer"]["k2_s2_per_m"]
assert j["accelerometer"]["sat_counts"] == 0 and j["gyroscope"]["sat_counts"] == 0
PY
"$tool" image encode "$dir/v1.json" -o "$dir/v1to2.bin"
[ "$(stat -c %s "$dir/v1to2.bin")" = 400 ]
cmp -i 8 -n 292 "$dir/p.bin" "$dir/v1to2.bin"   # serial .. G: the old terms unchanged
# Flip one byte: must be refused, with the reason.
python3 - "$dir/p.bin" "$dir/bad.bin" <<'PY'
import sys
b = bytearray(open(sys.argv[1], 'rb').read()); b[100] ^= 0x10
open(sys.argv[2], 'wb').write(b)
PY
if "$tool" image decode "$dir/bad.bin" > "$dir/out.txt" 2> "$dir/err.txt"; then
  echo "a damaged image was accepted"; exit 1
fi
grep -q "CRC mismatch" "$dir/err.txt" || { cat "$dir/err.txt"; exit 1; }
# A missing field in the JSON is named.
python3 - "$params" "$dir/broken.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); del j["gyroscope"]["m"]
json.dump(j, open(sys.argv[2], 'w'))
PY
if "$tool" image encode "$dir/broken.json" -o "$dir/x.bin" 2> "$dir/err2.txt"; then
  echo "a broken JSON was accepted"; exit 1
fi
grep -q 'missing "m"' "$dir/err2.txt" || { cat "$dir/err2.txt"; exit 1; }
[ ! -e "$dir/x.bin" ]
echo "image round trip ok"
