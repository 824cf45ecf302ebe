"""Reference side of the Allan deviation checks (tests/allan/stage.cmake).

  allantools_ref.py compare SERIES.bin RATE OURS.csv   -> exit 0 if every tau agrees to 1e-9
  allantools_ref.py bench SERIES.bin RATE TAUS.txt     -> prints BENCH allan_ref_seconds

Runs inside the venv that run_ref.sh creates (allantools + numpy from PyPI).
"""
import sys
import time

import numpy as np
import allantools


def load(path):
    return np.fromfile(path, dtype="<f8")


def compare(series, rate, ours_csv):
    y = load(series)
    ours = np.loadtxt(ours_csv, delimiter=",", ndmin=2)
    m_ours = ours[:, 0].astype(int)
    taus = m_ours / rate
    t2, ad, _ade, ns = allantools.oadev(y, rate=rate, data_type="freq", taus=taus)
    m_ref = np.round(np.asarray(t2) * rate).astype(int)
    ok = True
    if not np.array_equal(m_ref, m_ours):
        missing = sorted(set(m_ours) ^ set(m_ref))
        print(f"FAIL: allantools computed other averaging factors (difference: {missing[:10]})")
        return 1
    if not np.array_equal(np.asarray(ns).astype(int), ours[:, 1].astype(int)):
        print("FAIL: the number of second differences per tau differs")
        ok = False
    rel = np.abs(ours[:, 3] - ad) / ad
    worst = int(np.argmax(rel))
    print(f"{len(taus)} taus (m = {m_ours[0]}..{m_ours[-1]}), N = {len(y)}; "
          f"largest relative difference {rel[worst]:.3e} at m = {m_ours[worst]}")
    if rel[worst] > 1e-9:
        print("FAIL: relative difference above 1e-9")
        ok = False
    return 0 if ok else 1


def bench(series, rate, taus_txt):
    y = load(series)
    taus = np.loadtxt(taus_txt, ndmin=1)
    best = 1e30
    for _ in range(2):
        t0 = time.perf_counter()
        allantools.oadev(y, rate=rate, data_type="freq", taus=taus)
        best = min(best, time.perf_counter() - t0)
    print(f"BENCH allan_ref_seconds {best:.4f} s  (allantools {allantools.__version__}, "
          f"{len(y)} samples, {len(taus)} taus, best of 2)")
    return 0


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "compare":
        sys.exit(compare(sys.argv[2], float(sys.argv[3]), sys.argv[4]))
    if mode == "bench":
        sys.exit(bench(sys.argv[2], float(sys.argv[3]), sys.argv[4]))
    sys.exit(2)
