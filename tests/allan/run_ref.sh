#!/bin/sh
# Allan deviation against the Python reference allantools (tests/allan/stage.cmake).
#   run_ref.sh compare PROBE WORKDIR    seeded series -> ours vs allantools.oadev, 1e-9 relative
#   run_ref.sh bench   PROBE WORKDIR    1e7 samples: BENCH allan_seconds and allan_ref_seconds
# The venv (allantools + numpy from PyPI) lives in WORKDIR/venv and is reused when present.
# If PyPI cannot be reached: with CI=true this FAILS (exit 1) with a clear message; elsewhere the
# test is skipped visibly (exit 77 = ctest SKIP_RETURN_CODE), never counted as passed.
set -u
mode=$1 probe=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
venv="$work/venv"
py="$venv/bin/python"

no_ref() {
  if [ "${CI:-}" = "true" ]; then
    echo "FAIL: $1 (CI=true: the allantools reference is required)" >&2
    exit 1
  fi
  echo "SKIP: $1 (not under CI: reported as skipped, not passed)" >&2
  exit 77
}

if ! "$py" -c "import allantools, numpy" 2>/dev/null; then
  rm -rf "$venv"
  python3 -m venv "$venv" >"$work/venv.log" 2>&1 || no_ref "python3 -m venv failed (Debian: python3-venv); see $work/venv.log"
  "$venv/bin/pip" install --disable-pip-version-check -q allantools numpy >>"$work/venv.log" 2>&1 ||
    no_ref "pip could not install allantools/numpy from PyPI; see $work/venv.log"
fi

case "$mode" in
  compare)
    "$probe" gen 20000 20240917 "$work/series.bin" || exit 1
    "$probe" adev "$work/series.bin" 100 "$work/ours.csv" || exit 1
    exec "$py" "$here/allantools_ref.py" compare "$work/series.bin" 100 "$work/ours.csv" ;;
  bench)
    "$probe" bench 10000000 "$work/bench.bin" "$work/bench_taus.txt" || exit 1
    "$py" "$here/allantools_ref.py" bench "$work/bench.bin" 100 "$work/bench_taus.txt"
    rc=$?
    rm -f "$work/bench.bin"
    exit $rc ;;
  *) echo "usage: run_ref.sh compare|bench PROBE WORKDIR" >&2; exit 2 ;;
esac
