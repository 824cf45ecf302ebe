#!/usr/bin/env bash
# strapcal import on the real recordings: every command line of tests/data/real/README.md runs
# as written and reports the sample count written after its '#'; the written session CSV reads
# back through `strapcal allan` (the native reader). Bad input: one "<file>:<line>: ..." error,
# exit status 1, and no output file. fit/check/allan take the same options.
set -euo pipefail
tool=$1 data=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
n=0
while IFS= read -r line; do
  case "$line" in
    "    strapcal import "*) ;;
    *) continue ;;
  esac
  cmd=${line#    strapcal import }
  expect=${cmd##*# }
  cmd=${cmd%%  #*}
  # shellcheck disable=SC2086 # the README's options are split as a shell would
  set -- $cmd
  in=$1
  shift
  args=()
  while [ $# -gt 0 ]; do
    if [ "$1" = --out ]; then args+=(--out "$dir/$2"); shift 2; else args+=("$1"); shift; fi
  done
  out=$(cd "$data" && "$tool" import "$in" "${args[@]}")
  echo "$out" | tail -1 | grep -q "($expect samples)" || { echo "$in: expected $expect: $out"; exit 1; }
  n=$((n + 1))
done < "$data/README.md"
[ "$n" -ge 10 ] || { echo "only $n import lines found in the README"; exit 1; }

# The imported session CSV is a native session: allan reads it without options.
"$tool" allan "$dir/tinit.csv" --out "$dir/a.csv" | grep -q "44930 samples"
# ... and the same file through the options directly.
"$tool" allan "$data/tomisuarez2_mpu6050/example_data_tinit_calc.csv" --out "$dir/a2.csv" \
  --rate 100 --columns acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb \
  | grep -q "4 metadata lines skipped"
cmp <(grep -v "^# source=" "$dir/a.csv") <(grep -v "^# source=" "$dir/a2.csv")

# Bad input: a NaN cell. One error line naming the file and line, status 1, nothing written.
{ head -n 20 "$data/tomisuarez2_mpu6050/imu_static_test.csv"; echo "1,2,nan,4,5,6";
  tail -n 300 "$data/tomisuarez2_mpu6050/imu_static_test.csv"; } > "$dir/bad.csv"
set +e
"$tool" import "$dir/bad.csv" --out "$dir/bad_out.csv" --rate 100 \
  --columns acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb 2> "$dir/err.txt"
rc=$?
set -e
[ "$rc" = 1 ] || { echo "exit status $rc"; exit 1; }
grep -q "bad.csv:21: NaN or infinity in field 3 (acc_z_lsb)" "$dir/err.txt" || { cat "$dir/err.txt"; exit 1; }
[ "$(wc -l < "$dir/err.txt")" = 1 ]
[ ! -e "$dir/bad_out.csv" ]
# fit with the options: the same error before any output file.
if "$tool" fit "$dir/bad.csv" --out "$dir/p.json" --rate 100 \
  --columns acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb 2> "$dir/err2.txt"; then
  echo "fit accepted a NaN"; exit 1
fi
grep -q "bad.csv:21: NaN" "$dir/err2.txt"
[ ! -e "$dir/p.json" ]
# A foreign file without options: the native reader's error points to --columns.
if "$tool" allan "$data/mikoff_mpu9150/imu0.log" --out "$dir/x.csv" 2> "$dir/err3.txt"; then
  echo "a headerless file was read as a session CSV"; exit 1
fi
grep -q "imu0.log:1: unknown column .*strapcal import --columns" "$dir/err3.txt" || { cat "$dir/err3.txt"; exit 1; }
[ ! -e "$dir/x.csv" ]
# A simulated session rewritten as a logger would (tab separated, foreign header, epoch times of
# 1.7e9 s, offset-binary counts, a text status column) fits through the options exactly as the
# native session does: same residual lines.
"$tool" simulate --out "$dir/sim.csv" --seed 3 > /dev/null
python3 - "$dir/sim.csv" "$dir/sim.tsv" <<'PY'
import sys
rows = [l.strip().split(',') for l in open(sys.argv[1]) if not l.startswith('#')][1:]
with open(sys.argv[2], 'w') as out:
    out.write("time\tax\tay\taz\tgx\tgy\tgz\ttemp\tstatus\n")
    for f in rows:
        us = 1700000000 * 10**6 + round(float(f[0]) * 1e6)
        counts = "\t".join(str(int(float(x)) + 32768) for x in f[1:7])
        out.write("%d.%06d\t%s\t%s\tOK\n" % (us // 10**6, us % 10**6, counts, f[7]))
PY
w="--acc-lsb 4.788e-3 --gyr-lsb 1.065e-3"
# shellcheck disable=SC2086
"$tool" fit "$dir/sim.csv" --out "$dir/p_native.json" -q $w | tail -3 | head -2 > "$dir/native.txt"
# shellcheck disable=SC2086
"$tool" fit "$dir/sim.tsv" --out "$dir/p_import.json" $w \
  --columns t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,temp_degc,- > "$dir/fit.txt"
grep -q "accelerometer counts: offset binary, 16 bits" "$dir/fit.txt" || { cat "$dir/fit.txt"; exit 1; }
grep -q "first sample at 1700000000 s" "$dir/fit.txt" || { head -8 "$dir/fit.txt"; exit 1; }
tail -3 "$dir/fit.txt" | head -2 | cmp - "$dir/native.txt" || { tail -3 "$dir/fit.txt"; cat "$dir/native.txt"; exit 1; }
echo "import of $n real files ok; offset-binary epoch logger file fits as the native session"
