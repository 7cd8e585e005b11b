"""The FMI 3.0 FMU (target/fmu/fmi3/BallScrewStage.fmu: the same library and variable table as
the FMI 2.0 one) in fmpy: it validates, fmpy's FMI 3.0 co-simulation gives the FMI 2.0
trajectory, and bad input gets fmi3Error.

Tolerance of the comparison: 1e-12 m in x (1e-9 m/s in v, 1e-6 N m in T_f, as in
test_simulate.py). Both FMUs run the same `Plant::advance` calls through the same library, and
fmpy feeds both the same inputs at the same times, so they agree bit for bit (the test prints
the largest difference); a current applied one step late would move x by > 1e-7 m.
"""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import H, STOP
from test_simulate import FRICTION, input_rows

TOL = {"x": 1e-12, "v": 1e-9, "T_f": 1e-6}


def test_fmpy_validates_the_fmi3_fmu(fmu3_path):
    problems = validate_fmu(str(fmu3_path))
    assert problems == [], "fmpy.validation.validate_fmu:\n" + "\n".join(problems)


def test_model_description_is_fmi3_with_the_same_variables(fmu3_path, model_description):
    md3 = read_model_description(str(fmu3_path))
    assert md3.fmiVersion == "3.0"
    assert md3.guid == model_description.guid, "instantiationToken = the FMI 2.0 GUID"
    assert md3.coSimulation.modelIdentifier == "BallScrewStage"
    assert md3.coSimulation.canGetAndSetFMUstate and md3.coSimulation.canSerializeFMUstate
    v3 = {v.name: v for v in md3.modelVariables}
    v2 = {v.name: v for v in model_description.modelVariables}
    assert v3["time"].causality == "independent"
    # Every FMI 2.0 variable but the Enumeration alias, with the same value reference.
    names2 = sorted(n for n in v2 if n != "friction_model_enum")
    assert sorted(n for n in v3 if n != "time") == names2
    for name in names2:
        assert v3[name].valueReference == v2[name].valueReference, name
        assert v3[name].causality == v2[name].causality, name
        if v2[name].type == "Real":
            assert v3[name].type == "Float64", name
            assert v3[name].start == v2[name].start, name
    fm = v3["friction_model"]
    assert fm.type == "Enumeration" and int(fm.start) == 1
    assert {i.name: int(i.value) for i in fm.declaredType.items} == FRICTION


def run(path, friction, encoding):
    rows = [(t, i, 0.0) for t, i in input_rows(encoding)]
    signals = np.array(rows, dtype=[("time", np.double), ("i", np.double), ("T_ext", np.double)])
    return simulate_fmu(
        str(path),
        fmi_type="CoSimulation",
        stop_time=STOP,
        output_interval=H,
        input=signals,
        output=["x", "v", "T_f"],
        start_values={"friction_model": FRICTION[friction]},
    )


@pytest.mark.parametrize("encoding", ["held", "exact"])
@pytest.mark.parametrize("friction", ["dahl", "approx", "none"])
def test_fmi3_simulation_gives_the_fmi2_trajectory(fmu_path, fmu3_path, friction, encoding):
    r2 = run(fmu_path, friction, encoding)
    r3 = run(fmu3_path, friction, encoding)
    assert len(r3) == len(r2) >= round(STOP / H) + 1
    np.testing.assert_array_equal(r3["time"], r2["time"])
    assert np.max(np.abs(r2["x"])) > 1e-3, "the stage barely moves"
    for name, tol in TOL.items():
        diff = np.abs(r3[name] - r2[name])
        print(f"{friction}/{encoding}: max |{name}_3 - {name}_2| = {diff.max():.3e}")
        assert diff.max() <= tol, f"{friction}/{encoding}: {name} differs by {diff.max():.3e}"


def test_bad_input_gets_fmi3_error(fmu3_path, tmp_path):
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave
    from fmpy.fmi1 import FMICallException

    md = read_model_description(str(fmu3_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu3_path), unzipdir=str(tmp_path / "fmu3"))
    messages = []

    def slave(token):
        s = FMU3Slave(
            guid=token,
            unzipDirectory=unzipped,
            modelIdentifier="BallScrewStage",
            instanceName="fmpy3",
        )
        s.instantiate(loggingOn=False, logMessage=lambda env, status, cat, msg: messages.append(msg))
        return s

    with pytest.raises(Exception):
        slave("{00000000-0000-8000-8000-000000000000}")  # wrong instantiationToken
    s = slave(md.guid)
    with pytest.raises(FMICallException):
        s.setFloat64([vr["i"]], [float("nan")])
    s.reset()
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)  # not initialized
    s.reset()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    s.setFloat64([vr["i"]], [5.0])
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    assert s.getFloat64([vr["x"]])[0] > 0.0
    with pytest.raises(FMICallException):
        s.setInt64([vr["friction_model"]], [0])  # a fixed parameter after initialization
    with pytest.raises(FMICallException):
        s.terminate()  # an error puts the instance in the error state: only reset or free
    s.reset()
    s.freeInstance()
    text = "\n".join(m.decode() if isinstance(m, bytes) else str(m) for m in messages)
    for needle in ["wrong instantiation token", "not finite", "illegal call sequence",
                   "fixed parameter friction_model"]:
        assert needle in text, f"no log message with {needle!r}:\n{text}"
