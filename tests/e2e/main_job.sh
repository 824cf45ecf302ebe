#!/usr/bin/env bash
# Runs the README's main command (Quick start, line 1) in a fresh clone of this repository in a
# temporary directory, then checks its before/after table against the thresholds below:
# gravity-magnitude error reduced >= 20x, gravity-direction error >= 5x, fixed-point error below
# a tenth of the sensor noise, exit status 0. The clone is of the committed state (HEAD).
# With SC_E2E_REUSE_BUILD=1 (scripts/test.sh sets it) and a checkout with nothing uncommitted
# and its host build done, the command runs in that checkout instead: it is then the same tree
# as a fresh clone of HEAD, and cloning would only build the same tool a second time (300 s of
# the clean-clone CI run). Otherwise, or when anything is uncommitted, it clones.
set -euo pipefail
src=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
if [ "${SC_E2E_REUSE_BUILD:-0}" = 1 ] && [ -z "$(git -C "$src" status --porcelain)" ] &&
  [ -x "$src/build/host/host/strapcal" ]; then
  echo "the checkout $src has nothing uncommitted: running in it, with its host build"
  cd "$src"
else
  git clone -q "$src" "$dir/strapcal"
  cd "$dir/strapcal"
fi
cmd=$(awk '/^#+ *Quick start/{q=1;next} q&&/^```/{if(c){exit}else{c=1;next}} q&&c&&NF{print}' README.md | sed -n 1p)
echo "main command: $cmd"
t0=$(date +%s)
SC_DEMO_OUT="$dir/out" bash -c "$cmd"
echo "main command finished in $(( $(date +%s) - t0 )) s (build included)"
/usr/bin/env python3 - "$dir/out/table.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
checks = [
    ("gravity-magnitude error reduced >= 20x", t["gravity_magnitude_rms_ratio"] >= 20),
    ("gravity-direction error reduced >= 5x", t["gravity_direction_rms_ratio"] >= 5),
    ("acc fixed-point error < 0.1 of the noise", t["quantisation_acc_over_noise"] < 0.1),
    ("gyro fixed-point error < 0.1 of the noise", t["quantisation_gyr_over_noise"] < 0.1),
]
for name, ok in checks:
    print("%-45s %s" % (name, "ok" if ok else "FAILED"))
print("ratios: magnitude %.0fx, direction %.0fx, quantisation %.2g / %.2g of the noise" % (
    t["gravity_magnitude_rms_ratio"], t["gravity_direction_rms_ratio"],
    t["quantisation_acc_over_noise"], t["quantisation_gyr_over_noise"]))
sys.exit(0 if all(ok for _, ok in checks) else 1)
PY
