"""The axis in a system simulation: BallScrewStage.fmu and the controller that `pilc export
--fmu` wrote, coupled by a small Gauss-Seidel master with fmpy. At each communication point
t_k the stage's x goes to the controller, the controller's i (which depends directly on x and
the reference) goes to the stage, then both step: pilc's own loop, sample for sample.

    python examples/two_fmus.py CONTROLLER.fmu REFERENCE.csv [--stage BallScrewStage.fmu]

REFERENCE.csv is `pilc feedforward ... --derivatives` output (t_s, r_m, r_dot_mps, r_ddot_mps2
are read). Prints the RMS and max tracking error. Without --stage the stage FMU is found as pilc
finds it (see machine.py).
"""

import argparse
import csv
import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from machine import packaged_fmu  # beside this script


class Slave:
    def __init__(self, path, tmp, name):
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(path, unzipdir=tmp),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def start(self, stop):
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def read_reference(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [
        (float(r["t_s"]), float(r["r_m"]), float(r["r_dot_mps"]), float(r["r_ddot_mps2"]))
        for r in rows
    ]


def run_loop(stage_path, controller_path, reference):
    """One trial of the two FMUs in Gauss-Seidel order; returns the lists t, x, i, e."""
    t_end = reference[-1][0]
    h = reference[1][0] - reference[0][0]
    out = {"t": [], "x": [], "i": [], "e": [], "f": []}
    with tempfile.TemporaryDirectory() as tmp:
        stage = Slave(stage_path, tmp + "/stage", "stage")
        ctrl = Slave(controller_path, tmp + "/controller", "controller")
        stage.start(t_end)
        ctrl.start(t_end)
        for k, (t, r, r_dot, r_ddot) in enumerate(reference):
            (x,) = stage.get("x")
            ctrl.set(r=r, r_dot=r_dot, r_ddot=r_ddot, x=x)
            i, e, f = ctrl.get("i", "e", "f")
            for name, v in zip(out, (t, x, i, e, f)):
                out[name].append(v)
            if k + 1 < len(reference):
                stage.set(i=i)
                stage.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        stage.close()
        ctrl.close()
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("controller")
    p.add_argument("reference")
    p.add_argument("--stage", help="the stage FMU (default: as pilc finds it)")
    args = p.parse_args()
    out = run_loop(args.stage or str(packaged_fmu()), args.controller, read_reference(args.reference))
    e = out["e"]
    rms = (sum(v * v for v in e) / len(e)) ** 0.5
    print(f"RMS error {rms * 1e6:.4f} um, max {max(abs(v) for v in e) * 1e6:.4f} um")


if __name__ == "__main__":
    main()
