"""The C test FMU of tests/c-axis-fmu (FeedAxis): fmpy accepts it, and it behaves as its
description says (position in mm, friction reaching 95 % of coulomb after `presliding`, steps of
at most 0.5 ms, no FMU state, fmi2Reset failing in the NoReset variant).

Artefacts: FEED_AXIS_FMU and FEED_AXIS_NO_RESET_FMU, by default
<target>/fmu/fixtures/FeedAxis.fmu and FeedAxisNoReset.fmu (bash tests/c-axis-fmu/build.sh).
"""

import math
import os
import pathlib
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import _artefact, _target_dir

HOW = "build it with `bash tests/c-axis-fmu/build.sh` (or run bash scripts/test.sh)"


@pytest.fixture(scope="module")
def feed_axis() -> pathlib.Path:
    default = _target_dir() / "fmu" / "fixtures" / "FeedAxis.fmu"
    return _artefact("FEED_AXIS_FMU", default, HOW)


@pytest.fixture(scope="module")
def feed_axis_no_reset() -> pathlib.Path:
    default = _target_dir() / "fmu" / "fixtures" / "FeedAxisNoReset.fmu"
    return _artefact("FEED_AXIS_NO_RESET_FMU", default, HOW)


def test_fmpy_validates_both_variants(feed_axis, feed_axis_no_reset):
    for path in (feed_axis, feed_axis_no_reset):
        problems = validate_fmu(str(path))
        assert problems == [], f"{path.name}:\n" + "\n".join(problems)


def test_declares_other_names_units_and_no_state(feed_axis):
    md = read_model_description(str(feed_axis))
    assert md.coSimulation.canGetAndSetFMUstate is False
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["drive.iq"].causality == "input" and by_name["drive.iq"].unit == "A"
    assert by_name["table.position"].unit == "mm"
    assert by_name["table.friction"].unit == "N.m"
    units = {u.name: u for u in md.unitDefinitions}
    assert units["mm"].baseUnit.m == 1 and units["mm"].baseUnit.factor == 0.001
    for name in ("inertia", "damping", "kt", "lead", "coulomb"):
        assert by_name[name].causality == "parameter", name


def _run(path, stop, current, step=5e-4, start_values=None):
    t = np.arange(0.0, stop + step / 2, step)
    signals = np.array(
        [(tk, current(tk)) for tk in t], dtype=[("time", np.double), ("drive.iq", np.double)]
    )
    return simulate_fmu(
        str(path),
        fmi_type="CoSimulation",
        stop_time=stop,
        output_interval=step,
        input=signals,
        output=["table.position", "table.velocity", "table.friction"],
        start_values=start_values or {},
    )


def test_friction_reaches_95_percent_after_presliding(feed_axis):
    """A slow push forward, then back: after the reversal the friction goes from +coulomb to
    -0.95 coulomb over `presliding` (0.008 mm) of travel. Tolerance 2 %: the travel per
    communication step at this speed is 0.06 % of presliding, and the RK4 error is smaller
    still; 2 % leaves room for the branch starting at the end of the RK4 step in which the
    velocity changed sign rather than at the exact reversal."""
    coulomb, kt = 2.5, 0.9
    hold = coulomb / kt
    # 0.3 A above the Coulomb level forward for 0.5 s, then 0.3 A above it backwards.
    result = _run(feed_axis, 1.5, lambda t: hold + 0.3 if t < 0.5 else -(hold + 0.3))
    x, f, v = result["table.position"], result["table.friction"], result["table.velocity"]
    rev = int(np.argmax(x))
    assert v[rev - 1] > 0 and v[rev + 1] <= 0
    travel = x[rev] - x[rev:]
    below = np.nonzero(f[rev:] <= -0.95 * coulomb)[0]
    assert below.size > 0, "the friction never reached -0.95 coulomb"
    width = travel[below[0]]
    assert abs(width - 0.008) < 0.02 * 0.008, f"95 % after {width} mm"
    # Positions are in mm: half a second at speeds of a few mm/s gives about a millimetre.
    assert 0.1 < x[rev] < 10.0


def test_steps_longer_than_half_a_millisecond_are_refused(feed_axis):
    with pytest.raises(Exception, match="status 3"):
        simulate_fmu(str(feed_axis), fmi_type="CoSimulation", stop_time=0.01, output_interval=1e-3)


def _slave(path, tmp_path):
    md = read_model_description(str(path))
    unzipdir = extract(str(path), unzipdir=str(tmp_path / path.stem))
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="test",
    )
    fmu.instantiate()
    return fmu, unzipdir


def test_no_fmu_state_and_reset_variants(feed_axis, feed_axis_no_reset, tmp_path):
    for path, reset_works in ((feed_axis, True), (feed_axis_no_reset, False)):
        fmu, unzipdir = _slave(path, tmp_path)
        try:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            with pytest.raises(FMICallException):
                fmu.getFMUstate()
            fmu.setReal([0], [5.0])
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=5e-4)
            assert fmu.getReal([1])[0] > 0.0
            if reset_works:
                fmu.reset()
                assert fmu.getReal([1])[0] == 0.0
            else:
                with pytest.raises(FMICallException):
                    fmu.reset()
        finally:
            fmu.freeInstance()
            shutil.rmtree(unzipdir, ignore_errors=True)


def test_lead_is_per_revolution(feed_axis):
    """x = lead / (2 pi) * angle: doubling the lead doubles the travel for the same current
    (friction off, so the motion is linear in the lead's effect on position only)."""
    runs = [
        _run(feed_axis, 0.2, lambda t: 1.0, start_values={"lead": lead, "friction.enabled": False})
        for lead in (10.0, 20.0)
    ]
    x1, x2 = runs[0]["table.position"][-1], runs[1]["table.position"][-1]
    assert math.isclose(x2, 2.0 * x1, rel_tol=1e-12), (x1, x2)
    assert os.path.basename(str(feed_axis)) == "FeedAxis.fmu"
