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


def test_fmpy_validates_the_controller(learned):
    assert validate_fmu(str(learned / "controller.fmu")) == []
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
