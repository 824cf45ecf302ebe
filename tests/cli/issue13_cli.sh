#!/usr/bin/env bash
# Regression tests of host defects found by attacking the CLI, as a user meets them:
#   5  a failing command leaves none of its outputs (fit, simulate)
#   6  temporary files do not follow planted symlinks; an output that is a symlink is refused
#   7  a parameter file with t_min_degc = -1e20 is refused by export and check (no hang)
#   8  physical arguments out of range or not finite are refused with the unit in the message
#   9  1e400 in a JSON, --rate 1e7 and --duration 1e12 are clear errors (exit 1), not internal
#      (exit 2)
#  10  an error message quotes at most ~80 characters of the offending field
# Each case failed before the fix (run against the parent commit).
set -uo pipefail
tool=$1 params=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_status RC PATTERN CMD...: exit status RC (README "Exit status": 1 bad input, 6 I/O
# error; never 2 = internal) and PATTERN in stderr.
expect_status() {
  local want=$1 pattern=$2; shift 2
  "$@" >"$dir/out.txt" 2>"$dir/err.txt"
  local rc=$?
  if [ $rc -ne "$want" ]; then bad "exit $rc (want $want): $*"; sed -n 1,3p "$dir/err.txt"; return; fi
  grep -qE -- "$pattern" "$dir/err.txt" || { bad "no /$pattern/ in the error of: $*"; cat "$dir/err.txt"; }
}
# expect_error PATTERN CMD...: bad input (exit 1).
expect_error() { expect_status 1 "$@"; }
# expect_io_error PATTERN CMD...: an output that cannot be created (exit 6).
expect_io_error() { expect_status 6 "$@"; }

# A small session with its truth, to fit.
"$tool" simulate -q --plan default --rate 100 --seed 3 --out "$dir/s.csv" \
  --save-truth "$dir/t.json" || { echo "simulate failed"; exit 1; }

# ---- 5: all outputs or none
expect_io_error "nodir" "$tool" fit -q "$dir/s.csv" --out "$dir/o.json" --image "$dir/o.bin" \
  --report "$dir/nodir/r.html"
[ -e "$dir/o.json" ] && bad "fit left o.json after failing on --report"
[ -e "$dir/o.bin" ] && bad "fit left o.bin after failing on --report"
mkdir "$dir/adir"
expect_error "directory" "$tool" fit -q "$dir/s.csv" --out "$dir/o.json" --image "$dir/o.bin" \
  --report "$dir/adir"
[ -e "$dir/o.json" ] && bad "fit left o.json when --report names a directory"
expect_io_error "nodir" "$tool" fit -q "$dir/s.csv" --out "$dir/nodir/o.json" --image "$dir/o.bin"
[ -e "$dir/o.bin" ] && bad "fit left o.bin after failing on --out"
for opt in --save-truth --save-plan; do
  expect_io_error "nodir" "$tool" simulate -q --plan static --duration 5 --out "$dir/x.csv" \
    $opt "$dir/nodir/f.json"
  [ -e "$dir/x.csv" ] && bad "simulate left x.csv after failing on $opt"
done
expect_io_error "nodir" "$tool" simulate -q --plan static --duration 5 --out "$dir/x.csv" \
  --imutk-acc "$dir/nodir/a.txt" --imutk-gyr "$dir/g.txt"
[ -e "$dir/x.csv" ] && bad "simulate left x.csv after failing on --imutk-acc"
[ -e "$dir/g.txt" ] && bad "simulate left g.txt after failing on --imutk-acc"
ls -A "$dir" | grep -q "\.tmp" && bad "temporary files left behind: $(ls -A "$dir" | grep tmp)"
# and a successful fit writes all three
"$tool" fit -q "$dir/s.csv" --out "$dir/o.json" --image "$dir/o.bin" --report "$dir/r.html" \
  >/dev/null 2>&1 || bad "fit with good outputs failed"
for f in o.json o.bin r.html; do [ -s "$dir/$f" ] || bad "fit did not write $f"; done

# ---- 6: symlinks
echo "precious" >"$dir/victim.txt"
"$tool" image encode "$params" -o "$dir/p.bin" || bad "image encode failed"
# The old temporary name PATH.tmp.<pid> was predictable: plant a link under the very pid the
# tool will run as (sh's $$, kept by exec).
sh -c 'ln -s "$1/victim.txt" "$1/back.json.tmp.$$" && exec "$2" image decode "$1/p.bin" -o "$1/back.json"' \
  sh "$dir" "$tool" >/dev/null 2>&1 || bad "image decode failed"
[ "$(cat "$dir/victim.txt")" = "precious" ] || bad "a planted symlink was followed"
ln -s "$dir/victim.txt" "$dir/link.json"
expect_error "symbolic link" "$tool" image decode "$dir/p.bin" -o "$dir/link.json"
[ "$(cat "$dir/victim.txt")" = "precious" ] || bad "writing to a symlink changed its target"
[ -L "$dir/link.json" ] || bad "the symlink was replaced"

# ---- 7: temperature ranges checked when the JSON is read
python3 - "$params" "$dir/cold.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); j["temperature"]["t_min_degc"] = -1e20
json.dump(j, open(sys.argv[2], "w"))
PY
expect_error "t_min_degc|temperature" timeout 20 "$tool" export "$dir/cold.json" --format px4 \
  -o "$dir/e.params"
[ -e "$dir/e.params" ] && bad "export wrote a file for a bad range"
expect_error "temperature" timeout 20 "$tool" check "$dir/cold.json" "$dir/s.csv"
expect_error "temperature" "$tool" image encode "$dir/cold.json" -o "$dir/c.bin"

# ---- 8: physical arguments
expect_error "--lat 200 deg.*-90..90 deg" "$tool" simulate -q --lat 200 --out "$dir/y.csv"
expect_error "--seed.*unsigned" "$tool" simulate -q --seed -1 --out "$dir/y.csv"
for b in 0 1 64; do
  expect_error "--acc-bits $b bits" "$tool" simulate -q --acc-bits $b --out "$dir/y.csv"
done
[ -e "$dir/y.csv" ] && bad "simulate wrote y.csv for bad arguments"
expect_error "--lat nan deg: not a finite" "$tool" check "$dir/t.json" "$dir/s.csv" --lat nan
expect_error "--g nan m/s\^2" "$tool" check "$dir/t.json" "$dir/s.csv" --g nan
expect_error "--g -5 m/s\^2" "$tool" check "$dir/t.json" "$dir/s.csv" --g -5
expect_error "--alt 1e\+09 m" "$tool" fit -q "$dir/s.csv" --out "$dir/z.json" --lat 45 --alt 1e9
expect_error "--alt -10000000 m" "$tool" fit -q "$dir/s.csv" --out "$dir/z.json" --lat 45 --alt -1e7
for w in -1 0 nan; do
  expect_error "--acc-lsb" "$tool" fit -q "$dir/s.csv" --out "$dir/z.json" --acc-lsb $w
done
expect_error "--t-ref nan degC" "$tool" fit -q "$dir/s.csv" --out "$dir/z.json" --t-ref nan
expect_error "--g 0 m/s\^2" "$tool" fit -q "$dir/s.csv" --out "$dir/z.json" --g 0
[ -e "$dir/z.json" ] && bad "fit wrote z.json for bad arguments"

# ---- 9: sizes and numbers that do not fit
python3 - "$params" "$dir/huge.json" <<'PY'
import sys
t = open(sys.argv[1]).read().replace('"t_ref_degc": 25.0', '"t_ref_degc": 1e400', 1)
assert "1e400" in t
open(sys.argv[2], "w").write(t)
PY
for c in "image encode $dir/huge.json -o $dir/h.bin" "check $dir/huge.json $dir/s.csv" \
         "export $dir/huge.json --format px4"; do
  expect_error "out of the range of a double" "$tool" $c
done
expect_error "--rate 10000000 Hz" "$tool" simulate -q --rate 1e7 --out "$dir/y.csv"
expect_error "--duration 1e\+12 s" "$tool" simulate -q --plan static --duration 1e12 \
  --out "$dir/y.csv"

# ---- 10: long fields are quoted short, non-printable bytes escaped
python3 - "$params" "$dir/longkey.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); j["accelerometer"]["x" * 100000 + "\u0001"] = 1
json.dump(j, open(sys.argv[2], "w"))
PY
expect_error "unknown key" "$tool" image encode "$dir/longkey.json" -o "$dir/k.bin"
[ "$(wc -c <"$dir/err.txt")" -lt 400 ] || bad "the error quoted $(wc -c <"$dir/err.txt") bytes"

if [ $fails -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "CLI regressions: all passed"
