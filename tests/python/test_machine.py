"""The machine side of a learning session, as a drive's software would do it: fmpy's FMU2Slave
on the packaged FMU is the axis, the feedback loop is the one of controller.json, and the only
exchange with pilc is files (trial<jj>/<method>.csv in, a measured CSV out) with `pilc step`
between trials. It reproduces `pilc run`'s per-trial RMS, max and theta for Case 1 through the
same FMU to 1e-9 relative (the requirement; the loop is the same arithmetic, so the figures
agree to the last bit, and the test reports the largest relative difference)."""

import csv
import json
import pathlib
import subprocess

import jsonschema
import numpy as np
import pandas as pd
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import ROOT

REL = 1e-9
SCHEMA = json.loads((ROOT / "docs" / "summary.schema.json").read_text())


def pilc(pilc_bin, cwd, *args):
    out = subprocess.run(
        [str(pilc_bin), *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return out


class Axis:
    """The plant FMU, stepped by hand at the controller's sample time."""

    def __init__(self, fmu_path, tmp):
        md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(str(fmu_path), unzipdir=str(tmp)),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="machine",
        )
        self.fmu.instantiate()

    def trial(self, controller, ff):
        """One trial: e = r - x, u = C(z) e (direct form II transposed of num/den), i = u + f
        held over each step. Returns the measured x, i and T_f."""
        fmu, vr = self.fmu, self.vr
        fmu.reset()
        fmu.setupExperiment(startTime=0.0, stopTime=float(ff["t_s"].iloc[-1]))
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        b, a, ts = controller["num"], controller["den"], controller["ts_s"]
        s0 = s1 = 0.0
        t, r, f = ff["t_s"].to_numpy(), ff["r_m"].to_numpy(), ff["f_A"].to_numpy()
        xs, is_, tfs = [], [], []
        for k in range(len(t)):
            x, t_f = fmu.getReal([vr["x"], vr["T_f"]])
            e = r[k] - x
            u = b[0] * e + s0
            s0 = s1 + b[1] * e - a[1] * u
            s1 = b[2] * e - a[2] * u
            i = u + f[k]
            xs.append(x)
            is_.append(i)
            tfs.append(t_f)
            if k + 1 < len(t):
                fmu.setReal([vr["i"]], [i])
                fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=ts)
        return xs, is_, tfs

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def write_measured(path, t, x, i, t_f, f):
    with open(path, "w", newline="") as out:
        w = csv.writer(out)
        w.writerow(["t_s", "x_m", "i_A", "T_f_Nm", "f_A"])
        for row in zip(t, x, i, t_f, f):
            w.writerow([repr(float(v)) for v in row])


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def test_machine_session_reproduces_pilc_run(pilc_bin, fmu_path, tmp_path):
    pilc(pilc_bin, tmp_path, "init", "--case", "1", "--out", "session")
    session = tmp_path / "session"
    controller = json.loads((session / "controller.json").read_text())
    axis = Axis(fmu_path, tmp_path / "fmu")
    methods = ["s-ilc", "conv-pilc", "prop-pilc"]
    try:
        for j in range(1, 11):
            args = ["step", "session", "--no-report"] if j < 10 else ["step", "session"]
            for m in methods:
                ff = pd.read_csv(session / f"trial{j:02d}" / f"{m}.csv")
                assert list(ff.columns) == ["t_s", "r_m", "f_A"]
                x, i, t_f = axis.trial(controller, ff)
                measured = tmp_path / f"measured-{j:02d}-{m}.csv"
                write_measured(measured, ff["t_s"], x, i, t_f, ff["f_A"])
                args += ["--measured", f"{m}={measured}"]
            pilc(pilc_bin, tmp_path, *args)
    finally:
        axis.close()

    pilc(pilc_bin, tmp_path, "run", "--case", "1", "--fmu", str(fmu_path), "--out", "run",
         "--no-report", "-q")
    got = json.loads((session / "summary.json").read_text())
    want = json.loads((tmp_path / "run" / "summary.json").read_text())
    errors = [e.message for e in jsonschema.Draft202012Validator(SCHEMA).iter_errors(got)]
    assert errors == [], errors
    worst = 0.0
    for m in methods:
        rows, ref = got["methods"][m]["trials"], want["methods"][m]["trials"]
        assert len(rows) == len(ref) == 10
        for a, b in zip(rows, ref):
            assert (a["trial"], a["reference"]) == (b["trial"], b["reference"])
            pairs = [(a["rms_m"], b["rms_m"]), (a["max_m"], b["max_m"])]
            if b["theta_next"] is not None:
                pairs += list(zip(a["theta_next"], b["theta_next"]))
                pairs += list(zip(a["theta_applied"], b["theta_applied"]))
            for x, y in pairs:
                assert rel(x, y) <= REL, f"{m} trial {a['trial']}: {x} vs {y}"
                worst = max(worst, rel(x, y))
    print(f"largest relative difference to pilc run: {worst:.3e}")

    # theta.json: the last estimate, every parameter named with its unit.
    theta = json.loads((session / "theta.json").read_text())
    last = want["methods"]["prop-pilc"]["trials"][-1]["theta_next"]
    assert [p["value"] for p in theta["methods"]["prop-pilc"]] == last
    assert [p["unit"] for p in theta["methods"]["prop-pilc"]] == ["A s^2/m", "A s/m", "A"]
    # The session's trial CSVs are those of a run folder, with the measured currents and
    # friction torques.
    trial = pd.read_csv(session / "prop-pilc" / "trial10.csv")
    run_trial = pd.read_csv(tmp_path / "run" / "prop-pilc" / "trial10.csv")
    assert list(trial.columns) == list(run_trial.columns)
    np.testing.assert_allclose(trial["T_f_Nm"], run_trial["T_f_Nm"], rtol=0, atol=0)
    np.testing.assert_allclose(trial["i_A"], run_trial["i_A"], rtol=0, atol=0)
    assert (session / "report.html").is_file()
    # After the schedule's last trial the session goes on with the last reference.
    nxt = pd.read_csv(session / "trial11" / "prop-pilc.csv")
    assert len(nxt) == 3001
