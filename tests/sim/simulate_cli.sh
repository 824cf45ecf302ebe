#!/usr/bin/env bash
# strapcal simulate: the CSV and the truth it writes are readable by the rest of the tool
# (the truth encodes to an image: it fits the firmware formats), a run is reproducible from its
# saved truth and plan, the imu_tk pair is written, and bad options / plans are refused with a
# one-line reason and a non-zero exit.
set -euo pipefail
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$tool" simulate --out "$dir/a.csv" --seed 11 --save-truth "$dir/t.json" --save-plan "$dir/p.json" \
  --imutk-acc "$dir/acc.txt" --imutk-gyr "$dir/gyr.txt" > "$dir/out.txt"
grep -q "13100 samples" "$dir/out.txt"
head -3 "$dir/a.csv" | grep -q '^t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,temp_degc$'
[ "$(grep -vc '^#' "$dir/a.csv")" = 13101 ]
[ "$(wc -l < "$dir/acc.txt")" = 13100 ] && [ "$(wc -l < "$dir/gyr.txt")" = 13100 ]
grep -q '"serial": "SIM-11"' "$dir/t.json"
grep -q '"simulation"' "$dir/t.json"
"$tool" image encode "$dir/t.json" -o "$dir/t.bin"
# Same truth + plan + seed -> the same bytes.
"$tool" simulate --out "$dir/b.csv" --truth "$dir/t.json" --plan "$dir/p.json" --seed 11 -q
cmp "$dir/a.csv" "$dir/b.csv"
# Another seed -> another session.
"$tool" simulate --out "$dir/c.csv" --truth "$dir/t.json" --seed 12 -q
! cmp -s "$dir/a.csv" "$dir/c.csv"
# Static plan with a duration and rate.
"$tool" simulate --out "$dir/s.csv" --plan static --duration 2 --rate 50 -q
[ "$(grep -vc '^#' "$dir/s.csv")" = 101 ]
# Refusals.
echo '{"schema": "strapcal-plan/1", "segments": [{"rest_s": 1, "typo": 1}]}' > "$dir/bad.json"
if "$tool" simulate --out "$dir/x.csv" --plan "$dir/bad.json" 2> "$dir/err.txt"; then
  echo "a bad plan was accepted"; exit 1
fi
grep -q 'segments\[0\]: unknown key "typo"' "$dir/err.txt" || { cat "$dir/err.txt"; exit 1; }
[ ! -e "$dir/x.csv" ]
if "$tool" simulate --out "$dir/x.csv" --plan nosuch 2> "$dir/err.txt"; then exit 1; fi
[ "$(wc -l < "$dir/err.txt")" = 1 ]
if "$tool" simulate --out "$dir/x.csv" --rate 0 2> "$dir/err.txt"; then exit 1; fi
grep -q "rate" "$dir/err.txt"
echo "simulate CLI ok"
