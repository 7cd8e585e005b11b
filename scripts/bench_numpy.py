"""The anchor of `pilc bench`: the learning update done with numpy and scipy's O(N) filters.

    python scripts/bench_numpy.py DIR

`pilc bench` writes DIR: `design.json` (the filters of the design and, per N, the repetitions)
and, per N, the inputs of one update as raw little-endian f64 (`n<N>_e.f64`, `n<N>_f.f64`,
`n<N>_psi<i>.f64`). This script does the same work as pilc's update, with the same filters and
the same least squares:

  S-ILC step  f~ = Q(f + L e): L by scipy.signal.lfilter (FIR over the IIR, run on e padded with
              `advance` zeros and shifted back), Q by numpy.convolve(..., "same");
  P-ILC LS    A = S_n P_n Psi, b = S_n P_n f~ by one lfilter call over the four signals, then the
              column-scaled least squares theta = argmin ||b - A theta|| with its singular values
              (the condition number pilc reports) by numpy.linalg.lstsq (LAPACK dgelsd), the
              fastest of numpy's least-squares routines here (numpy.linalg.qr of [A | b] is
              slower).

`pilc bench` runs it with one BLAS thread (OPENBLAS_NUM_THREADS=1), as pilc's update has one.
It prints one JSON line per N: {"n": N, "median_s": ..., "reps": ..., "theta": [...]}, so that
`pilc bench` can check both did the same work (theta agrees) and quote the time beside its own.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np
import scipy.signal


def load(path):
    return np.fromfile(path, dtype="<f8")


def update(d, e, f, psi):
    # S-ILC step: f~ = Q(f + L e).
    adv = d["l_advance"]
    le = scipy.signal.lfilter(d["l_fir"], d["l_den"], np.concatenate([e, np.zeros(adv)]))[adv:]
    f_tilde = np.convolve(f + le, d["q_taps"], mode="same")
    # P-ILC: A = S_n P_n Psi and b = S_n P_n f~, one call over the stacked signals.
    filtered = scipy.signal.lfilter(d["sp_b"], d["sp_a"], np.vstack([psi, f_tilde]), axis=1)
    a, b = filtered[:-1].T, filtered[-1]
    col_norm = np.linalg.norm(a, axis=0)
    b_norm = np.linalg.norm(b)
    y, _, _, sv = np.linalg.lstsq(a / col_norm, b / b_norm, rcond=None)
    cond = sv[0] / sv[-1]
    return y * b_norm / col_norm, cond


def main():
    folder = Path(sys.argv[1])
    d = json.loads((folder / "design.json").read_text())
    for key in ("l_fir", "l_den", "q_taps", "sp_b", "sp_a"):
        d[key] = np.asarray(d[key])
    for case in d["cases"]:
        n, reps = case["n"], case["reps"]
        e = load(folder / f"n{n}_e.f64")
        f = load(folder / f"n{n}_f.f64")
        psi = np.vstack([load(folder / f"n{n}_psi{i}.f64") for i in range(case["p"])])
        times = []
        for _ in range(reps):
            t0 = time.perf_counter()
            theta, _ = update(d, e, f, psi)
            times.append(time.perf_counter() - t0)
        print(
            json.dumps(
                {"n": n, "median_s": float(np.median(times)), "reps": reps, "theta": theta.tolist()}
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
