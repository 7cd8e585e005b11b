"""fmpy.simulate_fmu on the packaged FMU against the plant on its own (the `trajectory` example
of the model crate), fed the same piecewise-constant current as the same CSV rows.

The current changes at t = 0.2505 s, 0.6005 s, ...: never on a communication point, where masters
disagree on whether the left or the right value applies. fmpy interpolates a Real input linearly
between rows, so every segment is written as two rows, (start, value) and (end, value): the input
is piecewise constant for fmpy and for the example alike. Two encodings of a change:

* `exact`: the change is two rows with the same time (fmpy's input event). The FMU declares
  canHandleVariableCommunicationStepSize="true", so fmpy ends a communication step at each change
  (0.25 -> 0.2505 -> 0.251) and the new current applies from its exact time on. The example must
  then do the same (split its step at the change) to agree.
* `held`: the change is a ramp over 1 us right after the change time (0.2505 -> 0.250501): no
  input event for fmpy, which samples the input at the grid points only, where it equals the
  segment's value; so the current of step k is the value in force at t_k for both tools (the
  zero-order hold of docs/protocol.md).

Tolerances (the two runs make the same plant calls up to rounding, not bit for bit: fmpy's step
is (k+1)*h - k*h, a few ulps off h; it interpolates the input with weights w and 1-w, which can
move the value by an ulp; split steps are computed differently):
  x    1e-12 m     (rounding moves x by ~1e-16 m; a change applied 0.5 ms late moves it > 1e-7 m)
  v    1e-9 m/s
  T_f  1e-6 N m    (the Dahl friction's slope is T_c ln 40 / x_region = 1.2e6 N m per m of x,
                    so 1e-12 m of x is up to 1.2e-6 N m of T_f)
"""

import csv
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import H, N, STOP

CHANGES = [0.2505, 0.6005, 0.9505, 1.3005, 1.6505, 2.0005, 2.4005, 2.7505]
VALUES = [5.5, 7.0, -6.0, -7.5, 6.5, -5.2, 6.0, -6.8, 0.0]  # [A], one per segment

TOL = {"x": 1e-12, "v": 1e-9, "T_f": 1e-6}

FRICTION = {"none": 0, "dahl": 1, "approx": 2}


RAMP = 1e-6  # [s] width of a change in the `held` encoding (well inside a 1 ms step)


def input_rows(encoding):
    """(time, i) rows: two per segment; a change at the same time (`exact`) or over RAMP."""
    edges = [0.0] + CHANGES + [STOP]
    rows = []
    for n, (value, t0, t1) in enumerate(zip(VALUES, edges[:-1], edges[1:])):
        start = t0 if n == 0 or encoding == "exact" else t0 + RAMP
        rows += [(start, value), (t1, value)]
    return rows


def write_input_csv(path, encoding):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time", "i"])
        for t, i in input_rows(encoding):
            w.writerow([repr(t), repr(i)])


def read_output_csv(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        assert header == ["time", "x", "v", "T_f"], f"trajectory output header {header}"
        rows = [tuple(float(c) for c in row) for row in reader if row]
    return np.array(rows, dtype=[("time", float), ("x", float), ("v", float), ("T_f", float)])


def run_example(trajectory_bin, tmp_path, friction, encoding):
    inp = tmp_path / "in.csv"
    out = tmp_path / f"out-{friction}.csv"
    write_input_csv(inp, encoding)
    cmd = [
        str(trajectory_bin),
        "--input", str(inp),
        "--step", "0.001",
        "--stop", "3.0",
        "--friction", friction,
        "--output", str(out),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{cmd} failed:\n{proc.stdout}\n{proc.stderr}"
    return read_output_csv(out)


def run_fmpy(fmu_path, friction, encoding):
    rows = [(t, i, 0.0) for t, i in input_rows(encoding)]  # T_ext = 0 (its start value)
    signals = np.array(rows, dtype=[("time", np.double), ("i", np.double), ("T_ext", np.double)])
    start_values = {} if friction == "dahl" else {"friction_model": FRICTION[friction]}
    result = simulate_fmu(
        str(fmu_path),
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=STOP,
        output_interval=H,
        input=signals,
        output=["x", "v", "T_f"],
        start_values=start_values,
    )
    # fmpy also records the extra communication points at the input changes: keep the grid.
    k = np.rint(result["time"] / H)
    on_grid = np.abs(result["time"] - k * H) <= 1e-9
    return result[on_grid]


def moves_and_reverses(traj):
    assert np.max(np.abs(traj["x"])) > 1e-3, "the stage barely moves"
    sign = np.sign(traj["v"][np.abs(traj["v"]) > 1e-9])
    reversals = int(np.count_nonzero(np.diff(sign)))
    assert reversals >= 4, f"only {reversals} reversals"


@pytest.mark.parametrize("encoding", ["held", "exact"])
@pytest.mark.parametrize("friction", ["dahl", "approx", "none"])
def test_fmpy_matches_trajectory_example(
    fmu_path, trajectory_bin, tmp_path, model_description, friction, encoding
):
    ref = run_example(trajectory_bin, tmp_path, friction, encoding)
    res = run_fmpy(fmu_path, friction, encoding)

    assert len(ref) == N + 1, f"trajectory example: {len(ref)} rows, want {N + 1}"
    assert len(res) == N + 1, f"fmpy: {len(res)} grid rows, want {N + 1}"
    np.testing.assert_allclose(ref["time"], np.arange(N + 1) * H, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["time"], ref["time"], rtol=0, atol=1e-9)
    moves_and_reverses(ref)

    variable_step = model_description.coSimulation.canHandleVariableCommunicationStepSize
    for name, tol in TOL.items():
        diff = np.abs(res[name] - ref[name])
        bad = np.flatnonzero(~(diff <= tol))
        assert bad.size == 0, (
            f"{friction}/{encoding}: fmpy and the trajectory example differ in {name} by up to "
            f"{np.nanmax(diff):.3e} (tolerance {tol:g}), first at t = {ref['time'][bad[0]]:.4f} s "
            f"(fmpy {res[name][bad[0]]!r}, example {ref[name][bad[0]]!r}). The FMU declares "
            f"canHandleVariableCommunicationStepSize={variable_step}: with true and the `exact` "
            f"encoding, fmpy applies each input change at its exact time (splitting the step); "
            f"the example must too."
        )
