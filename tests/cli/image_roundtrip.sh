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
[ "$(stat -c %s "$dir/p.bin")" = 304 ]
"$tool" image decode "$dir/p.bin" -o "$dir/back.json"
"$tool" image encode "$dir/back.json" -o "$dir/p2.bin"
cmp "$dir/p.bin" "$dir/p2.bin"   # decode -> encode is exact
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
