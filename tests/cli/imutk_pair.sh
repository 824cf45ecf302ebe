#!/usr/bin/env bash
# The imu_tk file pair as published (issue 26 item 4): raw 16-bit offset-binary counts centred
# near 32768, 100 Hz, a 50 s initial rest. fit, inspect, check and import read it with no
# option (the encoding is detected and said); forcing the counts to be taken as written
# (--encoding twos) reproduces the old refusal, which must now be a sentence.
set -euo pipefail
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$tool" simulate -q -o "$dir/s.csv" --seed 11 --rate 100 --offset-binary \
  --imutk-acc "$dir/acc.txt" --imutk-gyr "$dir/gyr.txt" --save-truth "$dir/truth.json"
# The pair is what imu_tk users have: t x y z, unsigned counts centred near 2^15.
python3 - "$dir/acc.txt" "$dir/gyr.txt" <<'PY'
import statistics, sys
for path in sys.argv[1:]:
    rows = [list(map(float, l.split())) for l in open(path) if l.strip()]
    assert all(len(r) == 4 for r in rows), path
    vals = [v for r in rows for v in r[1:]]
    assert min(vals) >= 0 and max(vals) <= 65535, (path, min(vals), max(vals))
    for k in range(1, 4):
        med = statistics.median(r[k] for r in rows)
        assert abs(med - 32768) < 0.75 * 32768, (path, k, med)
    if "gyr" in path:
        assert all(abs(statistics.median(r[k] for r in rows) - 32768) < 200 for k in (1, 2, 3))
PY
"$tool" fit --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" --lat 45 -o "$dir/p.json" \
  --truth "$dir/truth.json" > "$dir/fit.txt" 2> "$dir/fit.err" ||
  { cat "$dir/fit.txt" "$dir/fit.err"; fail "fit refused the offset-binary imu_tk pair"; }
grep -q "accelerometer counts: offset binary, 16 bits (32768 subtracted)" "$dir/fit.txt" ||
  fail "fit does not say the accelerometer counts were offset binary"
grep -q "gyro counts: offset binary, 16 bits (32768 subtracted)" "$dir/fit.txt" ||
  fail "fit does not say the gyro counts were offset binary"
[ -s "$dir/p.json" ] || fail "fit wrote no parameter set"
# As a user would, with no option at all (weights estimated, standard gravity).
"$tool" fit --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" -o "$dir/bare.json" > "$dir/bare.txt" 2>&1 ||
  { cat "$dir/bare.txt"; fail "fit with no option refused the pair"; }
grep -q "gyro counts: offset binary, 16 bits" "$dir/bare.txt" || fail "bare fit: encoding not said"
"$tool" inspect --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" --lat 45 --json > "$dir/i.json"
python3 - "$dir/i.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["fit"]["ok"] is True, j["fit"]["error"]
assert len(j["rests"]) >= 18, len(j["rests"])
PY
"$tool" check "$dir/p.json" --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" --lat 45 > "$dir/check.txt" ||
  { cat "$dir/check.txt"; fail "check refused the pair"; }
# import: the pair becomes a session CSV with signed counts.
"$tool" import --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" -o "$dir/imp.csv" > "$dir/imp.txt"
grep -q "gyro counts: offset binary, 16 bits" "$dir/imp.txt" || fail "import: encoding not said"
python3 - "$dir/imp.csv" "$dir/s.csv" <<'PY'
import sys
def rows(p):
    return [l.split(",") for l in open(p) if l.strip() and not l.startswith("#")][1:]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
assert len(a) == len(b), (len(a), len(b))
# The simulator's session CSV holds the same counts offset by 2^15: the import took it off.
for ra, rb in zip(a[::500], b[::500]):
    for k in range(1, 7):
        assert float(ra[k]) == float(rb[k]) - 32768, (ra, rb)
PY
# An explicit layout option does not apply to the pair: a one-line error.
if "$tool" fit --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" --rate 100 -o "$dir/x.json" \
  2> "$dir/err.txt"; then fail "fit took --rate with the imu_tk pair"; fi
grep -q "take only --encoding and --bits" "$dir/err.txt" || fail "unclear: $(cat "$dir/err.txt")"
[ ! -e "$dir/x.json" ] || fail "a refused fit left a file"
# The counts taken as written (the old behaviour): refused, with a sentence, nothing written.
if "$tool" fit --acc "$dir/acc.txt" --gyr "$dir/gyr.txt" --encoding twos -o "$dir/x.json" \
  2> "$dir/err.txt"; then fail "fit accepted counts offset by 32768 as signed"; fi
cat "$dir/err.txt"
[ "$(wc -l < "$dir/err.txt")" -le 2 ] || fail "the refusal is not one message"
grep -q "(poses not diverse: 0: " "$dir/err.txt" && fail "the refusal is still the old jargon"
[ ! -e "$dir/x.json" ] || fail "a refused fit left a file"
echo "imutk pair ok"
