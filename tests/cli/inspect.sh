#!/usr/bin/env bash
# strapcal inspect: on a simulated default-plan session the JSON names 19 rests, 18 distinct
# orientations, 18 of 26 cube directions covered, an initial rest and a fit that would succeed;
# --plot writes an SVG (when gnuplot is installed); a session that cannot be detected is refused
# with a message and a non-zero exit.
set -euo pipefail
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$tool" --help | grep -q inspect
"$tool" simulate -o "$dir/s.csv" --seed 7 -q
"$tool" inspect "$dir/s.csv" --lat 45 --json > "$dir/i.json"
python3 - "$dir/i.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["schema"] == "strapcal-inspect/1", j["schema"]
assert len(j["rests"]) == 19, len(j["rests"])
assert j["orientations"] == 18, j["orientations"]
assert j["cube"]["covered"] == 18, j["cube"]["covered"]
assert j["initial_rest"]["present"] is True
assert j["fit"]["ok"] is True, j["fit"]["error"]
assert j["verdict"].startswith("fit would succeed"), j["verdict"]
assert sum(1 for c in j["detector"]["candidates"] if c["chosen"]) == 1
PY
"$tool" inspect "$dir/s.csv" > "$dir/i.txt"
grep -q "^verdict: fit would succeed" "$dir/i.txt"
grep -q "cube directions covered (a rest within 20 deg): 18 of 26" "$dir/i.txt"
if command -v gnuplot > /dev/null; then
  "$tool" inspect "$dir/s.csv" --plot "$dir/s.svg" > /dev/null
  grep -q "<svg" "$dir/s.svg"
fi
# Too short to detect anything: refused, nothing printed as a verdict.
head -n 50 "$dir/s.csv" > "$dir/short.csv"
if "$tool" inspect "$dir/short.csv" > "$dir/out.txt" 2> "$dir/err.txt"; then
  echo "a 40-sample session was inspected"; exit 1
fi
grep -q "too few samples" "$dir/err.txt" || { cat "$dir/err.txt"; exit 1; }
echo "inspect ok"
