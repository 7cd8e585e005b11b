"""A machine for a pilc learning session: runs one trial of one method and writes the measured
file, reading and writing nothing but the session's files. Here the axis is BallScrewStage.fmu
driven by fmpy; on a real machine the same loop runs in the drive, and this is the file format.

    python examples/machine.py SESSION TRIAL METHOD OUT.csv [--fmu BallScrewStage.fmu]

Reads SESSION/controller.json (the discrete PID) and SESSION/trial<TRIAL>/<METHOD>.csv
(t_s,r_m,f_A); closes the loop i[k] = C(z)(r[k] - x[k]) + f[k] at ts_s; writes OUT.csv with
t_s,x_m,i_A (time, measured position, applied current), one row per sample. Without --fmu the
FMU is found as pilc finds it: packaged beside the `pilc` on PATH (<target>/fmu/ for
<target>/release/pilc), else in this repository's target/fmu/.
"""

import argparse
import csv
import json
import pathlib
import shutil
import sys
import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def packaged_fmu():
    """BallScrewStage.fmu where `cargo xtask fmu` packages it for the `pilc` on PATH, else for
    this repository (paths from this script, not from the working directory)."""
    places = []
    pilc = shutil.which("pilc")
    if pilc:
        places.append(pathlib.Path(pilc).resolve().parent.parent / "fmu" / "BallScrewStage.fmu")
    places.append(pathlib.Path(__file__).resolve().parent.parent / "target" / "fmu" / "BallScrewStage.fmu")
    for p in places:
        if p.is_file():
            return p
    sys.exit("error: no BallScrewStage.fmu at " + " or ".join(map(str, places))
             + " (`cargo xtask fmu` packages it; or give --fmu)")


def run_trial(fmu_path, controller, rows):
    """Closes the loop over one trial; returns the measured positions and currents."""
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    with tempfile.TemporaryDirectory() as tmp:
        fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(fmu_path, unzipdir=tmp),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="machine",
        )
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=rows[-1][0])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        b, a, ts = controller["num"], controller["den"], controller["ts_s"]
        s0 = s1 = 0.0  # C(z), direct form II transposed
        xs, currents = [], []
        for k, (t, r, f) in enumerate(rows):
            (x,) = fmu.getReal([vr["x"]])
            e = r - x
            u = b[0] * e + s0
            s0 = s1 + b[1] * e - a[1] * u
            s1 = b[2] * e - a[2] * u
            i = u + f
            xs.append(x)
            currents.append(i)
            if k + 1 < len(rows):
                fmu.setReal([vr["i"]], [i])
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=ts)
        fmu.terminate()
        fmu.freeInstance()
    return xs, currents


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("session", type=pathlib.Path)
    p.add_argument("trial", type=int)
    p.add_argument("method")
    p.add_argument("out", type=pathlib.Path)
    p.add_argument("--fmu", type=pathlib.Path, help="the stage FMU (default: as pilc finds it)")
    args = p.parse_args()
    fmu = str(args.fmu or packaged_fmu())
    controller = json.loads((args.session / "controller.json").read_text())
    with open(args.session / f"trial{args.trial:02d}" / f"{args.method}.csv", newline="") as f:
        reader = csv.reader(f)
        assert next(reader) == ["t_s", "r_m", "f_A"]
        rows = [tuple(map(float, row)) for row in reader]
    xs, currents = run_trial(fmu, controller, rows)
    with open(args.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "x_m", "i_A"])
        for (t, _, _), x, i in zip(rows, xs, currents):
            w.writerow([repr(t), repr(x), repr(i)])


if __name__ == "__main__":
    main()
