"""The controller FMU that `pilc export --fmu` writes for a session: fmpy validates it, its
library takes the session's values from its modelDescription.xml (the master sets nothing),
and coupled with BallScrewStage.fmu by a Gauss-Seidel master with fmpy it reproduces pilc's
trial error to 1e-9 m (the requirement; the loop is pilc's, sample for sample, and the test
reports the largest difference)."""

import io
import json
import subprocess
import sys
import zipfile

import numpy as np
import pandas as pd
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples"))
import machine  # noqa: E402  (examples/machine.py: the machine side of a session)
import two_fmus  # noqa: E402  (examples/two_fmus.py: the Gauss-Seidel master)

TOL_E = 1e-9  # m


def pilc(pilc_bin, cwd, *args):
    out = subprocess.run([str(pilc_bin), *args], cwd=cwd, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return out


@pytest.fixture(scope="module")
def learned(pilc_bin, fmu_path, tmp_path_factory):
    """A Case 1 session of prop-pilc with trials 1-5 learned on the FMU; trial 6 is ref2."""
    tmp = tmp_path_factory.mktemp("session")
    pilc(pilc_bin, tmp, "init", "--case", "1", "--methods", "prop-pilc", "--out", "s")
    s = tmp / "s"
    controller = json.loads((s / "controller.json").read_text())
    for j in range(1, 6):
        ff = pd.read_csv(s / f"trial{j:02d}" / "prop-pilc.csv")
        rows = list(ff.itertuples(index=False, name=None))
        x, i = machine.run_trial(str(fmu_path), controller, rows)
        pd.DataFrame({"t_s": ff["t_s"], "x_m": x, "i_A": i}).to_csv(
            tmp / f"m{j}.csv", index=False, float_format="%.17g")
        pilc(pilc_bin, tmp, "step", "s", "--no-report", "--measured", f"prop-pilc=m{j}.csv")
    pilc(pilc_bin, tmp, "export", "s", "--method", "prop-pilc", "--fmu", "controller.fmu")
    pilc(pilc_bin, tmp, "feedforward", "s", "--reference", "ref2", "--derivatives",
         "--out", "ref2.csv")
    return tmp


def test_fmpy_validates_the_controller(learned, fmu_path):
    assert validate_fmu(str(learned / "controller.fmu")) == []
    # The generic FMU it is a copy of, packaged beside the stage by `cargo xtask fmu`.
    template = fmu_path.parent / "PilcController.fmu"
    assert validate_fmu(str(template)) == []
    assert read_model_description(str(template)).guid != read_model_description(
        str(learned / "controller.fmu")).guid
    md = read_model_description(str(learned / "controller.fmu"))
    by_name = {v.name: v for v in md.modelVariables}
    theta = json.loads((learned / "s" / "theta.json").read_text())["methods"]["prop-pilc"]
    for k, p in enumerate(theta):
        assert float(by_name[f"theta_{k + 1}"].start) == p["value"]
    # i depends directly on every input (ModelStructure).
    i = next(u for u in md.outputs if u.variable.name == "i")
    assert sorted(v.name for v in i.dependencies) == ["r", "r_ddot", "r_dot", "x"]


def test_two_fmus_reproduce_pilcs_trial(learned, pilc_bin, fmu_path):
    pilc(pilc_bin, learned, "run", "--case", "1", "--methods", "prop-pilc", "--trials", "6",
         "--fmu", str(fmu_path), "--out", "run", "--no-report", "-q")
    want = pd.read_csv(learned / "run" / "prop-pilc" / "trial06.csv")
    ref = two_fmus.read_reference(learned / "ref2.csv")
    got = two_fmus.run_loop(str(fmu_path), str(learned / "controller.fmu"), ref)
    diff = np.max(np.abs(np.array(got["e"]) - want["e_m"].to_numpy()))
    print(f"two FMUs vs pilc, trial 6 (ref2): max |e - e_pilc| = {diff:.3e} m")
    assert diff <= TOL_E
    # The controller's feedforward is the one pilc applied.
    np.testing.assert_allclose(got["f"], want["f_A"], rtol=0, atol=1e-12)


def test_edited_start_values_are_refused(learned, fmu_path, tmp_path):
    """The start values are the FMU's identity: an XML edited by hand no longer instantiates."""
    src = learned / "controller.fmu"
    edited = tmp_path / "edited.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(edited, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                md = read_model_description(str(src))
                start = next(v.start for v in md.modelVariables if v.name == "theta_3")
                data = data.replace(f'start="{start}"'.encode(), b'start="9"', 1)
            zout.writestr(item, data)
    ref = two_fmus.read_reference(learned / "ref2.csv")
    with pytest.raises(Exception, match="Failed to instantiate"):
        two_fmus.run_loop(str(fmu_path), str(edited), ref[:3])


# --- The same system as an SSP in libcosim ------------------------------------------------------

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="axis">
  <ssd:System name="axis">
    <ssd:Elements>
      <ssd:Component name="stage" source="resources/BallScrewStage.fmu">
        <ssd:Connectors>
          <ssd:Connector name="i" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="controller" source="resources/PilcController.fmu">
        <ssd:Connectors>
          <ssd:Connector name="x" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="i" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="stage" startConnector="x" endElement="controller" endConnector="x"/>
      <ssd:Connection startElement="controller" startConnector="i" endElement="stage" endConnector="i"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="3"/>
</ssd:SystemStructureDescription>
"""


def run_libcosim(ssp_dir, reference):
    """The SSP in libcosim's fixed-step master; the reference (unconnected controller inputs)
    set each step by an override manipulator. Returns x at every t_k."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    h = reference[1][0] - reference[0][0]
    ex = CosimExecution.from_ssp_file(str(ssp_dir), step_size=round(h * 1e9))
    stage = ex.slave_index_from_instance_name("stage")
    ctrl = ex.slave_index_from_instance_name("controller")
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(ctrl)}
    x_vr = next(v.reference for v in ex.slave_variables(stage) if v.name.decode() == "x")
    override = CosimManipulator.create_override()
    ex.add_manipulator(override)
    last = CosimObserver.create_last_value()
    ex.add_observer(last)
    xs = []
    for k, (_, r, r_dot, r_ddot) in enumerate(reference):
        override.slave_real_values(ctrl, [vr["r"], vr["r_dot"], vr["r_ddot"]], [r, r_dot, r_ddot])
        xs.append(last.last_real_values(stage, [x_vr])[0] if k > 0 else 0.0)
        if k + 1 < len(reference):
            assert ex.step()
    return np.array(xs)


def run_jacobi(stage_path, controller_path, reference, tmp):
    """libcosim's order with fmpy: both FMUs step from inputs set before the step, then their
    outputs are read and passed on for the next one. x reaches i one step late."""
    h = reference[1][0] - reference[0][0]
    stage = two_fmus.Slave(stage_path, str(tmp / "stage"), "stage")
    ctrl = two_fmus.Slave(controller_path, str(tmp / "ctrl"), "ctrl")
    stage.start(reference[-1][0])
    ctrl.start(reference[-1][0])
    (x,) = stage.get("x")
    (i,) = ctrl.get("i")
    xs = []
    for k, (t, r, r_dot, r_ddot) in enumerate(reference):
        xs.append(x)
        if k + 1 == len(reference):
            break
        stage.set(i=i)
        ctrl.set(x=x, r=r, r_dot=r_dot, r_ddot=r_ddot)
        stage.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        (x,) = stage.get("x")
        (i,) = ctrl.get("i")
    stage.close()
    ctrl.close()
    return np.array(xs)


def rms(v):
    return float(np.sqrt(np.mean(np.square(v))))


def test_libcosim_runs_the_ssp_one_step_late_and_what_it_costs(learned, fmu_path, tmp_path):
    ssp = tmp_path / "axis"
    (ssp / "resources").mkdir(parents=True)
    (ssp / "SystemStructure.ssd").write_text(SSD)
    (ssp / "resources" / "BallScrewStage.fmu").write_bytes(fmu_path.read_bytes())
    (ssp / "resources" / "PilcController.fmu").write_bytes(
        (learned / "controller.fmu").read_bytes())
    ref = two_fmus.read_reference(learned / "ref2.csv")
    r = np.array([q[1] for q in ref])
    x_cosim = run_libcosim(ssp, ref)
    x_jacobi = run_jacobi(str(fmu_path), str(learned / "controller.fmu"), ref, tmp_path)
    gs = two_fmus.run_loop(str(fmu_path), str(learned / "controller.fmu"), ref)
    e_gs, e_cosim = np.array(gs["e"]), r - x_cosim
    # libcosim is the Jacobi order exactly (same FMUs, same arithmetic).
    assert np.max(np.abs(x_cosim - x_jacobi)) <= 1e-12
    # The delay is real and costs accuracy: a 1 ms lag in a 30 Hz loop.
    print(
        f"trial 6 (ref2) of the session's prop-pilc: RMS |e| Gauss-Seidel {rms(e_gs) * 1e6:.4f} um, "
        f"libcosim {rms(e_cosim) * 1e6:.4f} um ({rms(e_cosim) / rms(e_gs):.2f}x); max "
        f"{np.max(np.abs(e_gs)) * 1e6:.4f} um vs {np.max(np.abs(e_cosim)) * 1e6:.4f} um"
    )
    assert rms(e_cosim) > 1.5 * rms(e_gs)
    assert np.all(np.isfinite(e_cosim)) and np.max(np.abs(e_cosim)) < 1e-4
