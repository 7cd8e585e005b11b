"""A second master: fmi-sim 0.7 (crates.io, on the rust-fmi importer; BALLSCREW_FMI_SIM, built
from tests/fmi-sim by scripts/fmi-sim.sh) runs the cross-check kit's FMU on the kit's `_in.csv`.

How the two masters feed the input to the FMU (read in fmi-sim 0.7's sim/fmi2/cs.rs and
sim/interpolation.rs, fmpy 0.3.32's simulateCS and Input; measured below). Both set the input at
each communication point t_k = t0 + k h, interpolated linearly between rows, before
fmi2DoStep(t_k, h); the FMU holds it over the step. They differ only at input steps (two rows
with one time), by up to one step:

* fmpy ends a communication interval at a step inside it (the FMU can handle variable step
  sizes), so the new value applies from its exact time; at a step exactly on a communication
  point it takes the value after the step (the RIGHT value).
* fmi-sim steps by h only and takes the value before a step at t_k (the LEFT value): a step
  reaches the FMU at the first communication point strictly after it. Inside an interval that is
  the next point; on a communication point, one step late.

The kit's input is continuous (no steps): fmpy finds no input event, splits no interval, and
both masters set the same value at every point (up to an ulp: fmi-sim interpolates as
v0 + f (v1 - v0), fmpy as w0 v0 + (1 - w0) v1; and fmi-sim steps by h, fmpy by t_{k+1} - t_k). So:

1. fmi-sim passes fmpy.cross_check.validate_result against `_ref.csv` (10 % band, see
   test_cross_check.py) and matches it within rounding (test_cross_check.TIGHT; measured
   max |dx| 4e-17 m; fmpy matches it bit for bit).
2. The offset, on a separate input: the kit's input with its steep ramps made steps.
   a. Steps inside intervals (at k h + h/2): fmi-sim differs from fmpy (measured max |dx|
      5.7e-5 m) and equals fmpy (within TIGHT) with each step moved to the next point.
   b. Steps on communication points: fmi-sim differs from fmpy (measured max |dx| 1.1e-4 m) and
      equals fmpy with each step one step later.
"""

import subprocess

import numpy as np
from fmpy.cross_check import validate_result
from fmpy.util import read_csv

from test_cross_check import OUTPUTS, max_diff, on_grid, read_kit, run_fmpy, tight_problems
from test_cross_check import pytestmark  # noqa: F401 (fmpy's scipy deprecation warning)

# A ~13 A change of current applied half a step or a step late moves x by tens of um; rounding
# moves it by ~1e-16 m (TIGHT allows 1e-14 m).
OFFSET_MIN = 1e-7
STEEP = 0.01  # [s]: a segment this short whose current changes is a steep ramp (a former step)


def write_input(path, inputs):
    """A CSV like the kit's: quoted names, full-precision floats."""
    lines = [",".join(f'"{n}"' for n in inputs.dtype.names)]
    lines += [",".join(repr(float(v)) for v in row) for row in inputs]
    path.write_text("\n".join(lines) + "\n")


def run_fmi_sim(fmi_sim_bin, fmu, in_csv, opt, tmp_path):
    out = tmp_path / f"{in_csv.stem}_fmi_sim.csv"
    cmd = [
        str(fmi_sim_bin), "--model", str(fmu), "-i", str(in_csv), "-o", str(out),
        "co-simulation",
        "-s", repr(opt["StartTime"]), "-f", repr(opt["StopTime"]),
        "--output-interval", repr(opt["StepSize"]),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{cmd} failed:\n{proc.stderr[-2000:]}"
    res = read_csv(str(out))
    assert list(res.dtype.names) == ["time"] + OUTPUTS, f"fmi-sim wrote {res.dtype.names}"
    return res


def grid_point(k, opt):
    return opt["StartTime"] + k * opt["StepSize"]  # as both masters compute t_k


def ramps_to_steps(inputs, new_time):
    """A copy of the kit's input with each steep ramp (rows j, j+1 less than STEEP apart, between
    holds) made a step at new_time(t_j, t_j+1): both rows moved to that time."""
    stepped = inputs.copy()
    t = stepped["time"]
    ramps = np.flatnonzero((np.diff(inputs["time"]) < STEEP) & (np.diff(inputs["i"]) != 0))
    assert len(ramps) >= 2, "the kit's input has no steep ramps"
    for j in ramps:
        for name in inputs.dtype.names[1:]:
            y = inputs[name]
            assert y[j - 1] == y[j] and y[j + 1] == y[j + 2], f"ramp at {t[j]} not between holds"
        t[j] = t[j + 1] = new_time(inputs["time"][j], inputs["time"][j + 1])
        assert t[j - 1] < t[j] < t[j + 2], f"step at {t[j]} leaves its holds"
    return stepped


def move_steps(inputs, new_time):
    """A copy with each step (two rows at one time t) moved to new_time(t)."""
    moved = inputs.copy()
    t = moved["time"]
    for j in np.flatnonzero(np.diff(inputs["time"]) == 0):
        t[j] = t[j + 1] = new_time(t[j])
        assert t[j - 1] < t[j] < t[j + 2], f"moved step at {t[j]} leaves its holds"
    return moved


def assert_tight(a, b, what):
    problems = tight_problems(a, b, what)
    assert not problems, problems


def test_fmi_sim_passes_cross_check(cross_check_kit, fmi_sim_bin, tmp_path):
    files, inputs, ref, opt = read_kit(cross_check_kit)
    res = run_fmi_sim(fmi_sim_bin, files["fmu"], files["in"], opt, tmp_path)
    assert len(res) == len(ref)
    np.testing.assert_allclose(res["time"], ref["time"], rtol=0, atol=1e-12)
    problem = validate_result(res, ref, opt["StartTime"], opt["StopTime"])
    assert problem is None, f"fmi-sim's result fails the cross-check: {problem}"
    # No input steps: the same inputs as the reference's, so rounding is all that differs.
    assert_tight(res, ref, "fmi-sim vs reference")
    assert_tight(res, run_fmpy(files["fmu"], inputs, opt), "fmi-sim vs fmpy")


def test_step_inside_an_interval_reaches_fmi_sim_at_the_next_point(
    cross_check_kit, fmi_sim_bin, tmp_path
):
    files, inputs, ref, opt = read_kit(cross_check_kit)
    h = opt["StepSize"]
    inside = ramps_to_steps(
        inputs, lambda t0, t1: grid_point(np.floor(0.5 * (t0 + t1) / h), opt) + 0.5 * h
    )
    off = np.abs(inside["time"] / h - np.rint(inside["time"] / h))
    assert np.count_nonzero(np.diff(inside["time"]) == 0) >= 2 and np.min(off[off > 0]) >= 0.4
    write_input(tmp_path / "inside.csv", inside)
    res = run_fmi_sim(fmi_sim_bin, files["fmu"], tmp_path / "inside.csv", opt, tmp_path)

    fmpy_inside = on_grid(run_fmpy(files["fmu"], inside, opt), h)  # fmpy split the intervals
    d = max_diff(res, fmpy_inside, "x")
    print(f"steps at k h + h/2, fmi-sim vs fmpy: max |dx| = {d:.3e} m")
    assert d > OFFSET_MIN, f"fmi-sim and fmpy agree ({d:.3e} m) at steps inside intervals"

    next_point = move_steps(inside, lambda t: grid_point(np.floor(t / h) + 1, opt))
    assert_tight(res, on_grid(run_fmpy(files["fmu"], next_point, opt), h), "fmi-sim vs fmpy, next")


def test_on_grid_step_fmi_sim_is_one_step_late(cross_check_kit, fmi_sim_bin, tmp_path):
    files, inputs, ref, opt = read_kit(cross_check_kit)
    h = opt["StepSize"]
    on = ramps_to_steps(inputs, lambda t0, t1: grid_point(np.floor(0.5 * (t0 + t1) / h), opt))
    write_input(tmp_path / "on_grid.csv", on)
    res = run_fmi_sim(fmi_sim_bin, files["fmu"], tmp_path / "on_grid.csv", opt, tmp_path)

    fmpy_on = run_fmpy(files["fmu"], on, opt)
    assert len(fmpy_on) == len(res), "fmpy split an interval at an on-grid step"
    d = max_diff(res, fmpy_on, "x")
    print(f"on-grid steps, fmi-sim vs fmpy: max |dx| = {d:.3e} m")
    assert d > OFFSET_MIN, f"fmi-sim and fmpy agree ({d:.3e} m) at on-grid steps"

    one_later = move_steps(on, lambda t: grid_point(np.rint(t / h) + 1, opt))
    assert_tight(res, on_grid(run_fmpy(files["fmu"], one_later, opt), h), "fmi-sim vs fmpy +h")


def test_fmi_sim_sets_the_integer_switch(fmi_sim_bin, fmu_path, tmp_path):
    """fmi-sim sets friction_model (an Integer) with --init-values: friction off and 1 A from
    rest give the frictionless closed form x = R K_T/D (t - tau (1 - exp(-t/tau))), tau = J/D,
    to 1e-12 m (RK4's error here is ~1e-14 m; with friction left on x stays below 1e-5 m)."""
    J, D, K_T, R = 0.015, 0.1, 0.715, 1.91e-3
    in_csv = tmp_path / "one_ampere.csv"
    in_csv.write_text('"time","i","T_ext"\n0.0,1.0,0.0\n3.0,1.0,0.0\n')
    results = {}
    for setting in ["friction_model=0", "friction_model=1"]:
        out = tmp_path / f"{setting.replace('=', '_')}.csv"
        cmd = [
            str(fmi_sim_bin), "--model", str(fmu_path), "-i", str(in_csv), "-o", str(out),
            "co-simulation", "-s", "0.0", "-f", "3.0", "--output-interval", "0.001",
            "--init-values", setting,
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, f"{cmd} failed:\n{proc.stderr[-2000:]}"
        results[setting] = read_csv(str(out))
    res = results["friction_model=0"]
    t = res["time"]
    assert len(t) == 3001 and abs(t[-1] - 3.0) < 1e-9, f"{len(t)} rows to t = {t[-1]}"
    tau = J / D
    err = np.abs(res["x"] - R * K_T / D * (t - tau * (1.0 - np.exp(-t / tau))))
    assert err.max() < 1e-12, f"max |x - closed form| = {err.max():.3e} m"
    assert np.all(res["T_f"] == 0.0)
    assert np.abs(results["friction_model=1"]["x"]).max() < 1e-5, "dahl holds the stage"
