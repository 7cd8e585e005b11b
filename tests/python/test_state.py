"""Step-by-step co-simulation with fmpy's FMU2Slave: FMU state get/set and serialization.

No tolerance: a restored state and the same inputs must give the same outputs bit for bit."""

import math

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from conftest import H, N

K_SNAPSHOT = 1500  # mid-run, after the first reversal of the motion


def current(k):
    return 6.0 * math.sin(2 * math.pi * 1.5 * k * H)


def vr_of(model_description):
    return {v.name: v.valueReference for v in model_description.modelVariables}


@pytest.fixture
def slave(model_description, unzipped):
    fmu = FMU2Slave(
        guid=model_description.guid,
        unzipDirectory=unzipped,
        modelIdentifier=model_description.coSimulation.modelIdentifier,
        instanceName="fmpy-state",
    )
    fmu.instantiate()
    yield fmu
    fmu.freeInstance()


def initialize(fmu, friction_model=None, vr=None):
    fmu.setupExperiment(startTime=0.0)
    if friction_model is not None:
        fmu.setInteger([vr["friction_model"]], [friction_model])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def run(fmu, vr, k0, k1):
    """Steps k0..k1 at t = k*h: the outputs (x, v, T_f) after each."""
    outs = [vr["x"], vr["v"], vr["T_f"]]
    rows = []
    for k in range(k0, k1):
        fmu.setReal([vr["i"]], [current(k)])
        fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        rows.append(tuple(fmu.getReal(outs)))
    return rows


@pytest.mark.parametrize("friction_model", [1, 2])
def test_get_set_state_reproduces_the_remainder(slave, model_description, friction_model):
    vr = vr_of(model_description)
    initialize(slave, friction_model, vr)
    run(slave, vr, 0, K_SNAPSHOT)
    state = slave.getFMUstate()
    tail = run(slave, vr, K_SNAPSHOT, N)
    assert max(abs(r[0]) for r in tail) > 1e-3, "the stage barely moves"
    slave.setFMUstate(state)
    assert run(slave, vr, K_SNAPSHOT, N) == tail
    slave.freeFMUstate(state)


def test_serialized_state_reproduces_the_remainder(slave, model_description, unzipped):
    vr = vr_of(model_description)
    initialize(slave, 2, vr)
    run(slave, vr, 0, K_SNAPSHOT)
    state = slave.getFMUstate()
    data = slave.serializeFMUstate(state)
    assert isinstance(data, (bytes, bytearray)) and len(data) > 0
    tail = run(slave, vr, K_SNAPSHOT, N)

    restored = slave.deSerializeFMUstate(data)
    slave.setFMUstate(restored)
    assert run(slave, vr, K_SNAPSHOT, N) == tail

    # In a second instance (initialised with the default friction law): the serialized state
    # carries everything, the friction law included.
    other = FMU2Slave(
        guid=model_description.guid,
        unzipDirectory=unzipped,
        modelIdentifier=model_description.coSimulation.modelIdentifier,
        instanceName="fmpy-state-other",
    )
    other.instantiate()
    try:
        initialize(other)
        other.setFMUstate(other.deSerializeFMUstate(data))
        assert other.getInteger([vr["friction_model"]]) == [2]
        assert run(other, vr, K_SNAPSHOT, N) == tail
    finally:
        other.freeInstance()


# The experiment preset of docs/protocol.md section 1a (Params::experiment() of the model crate),
# written as an importer would: by name, f_res before J_m.
EXPERIMENT = {
    "f_res": 150.0,
    "J_m": 0.010,
    "zeta_res": 0.03,
    "q_enc": 10e-9,
    "noise_std": 0.02,
    "noise_seed": 16.0,
    "ripple_amplitude": 0.08,
    "ripple_wavelength": 2e-3,
    "max_substep": 5e-5,
}


def initialize_experiment(fmu, vr, **changes):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    values = {**EXPERIMENT, **changes}
    fmu.setReal([vr[n] for n in values], list(values.values()))
    fmu.exitInitializationMode()


def test_experiment_state_round_trip(slave, model_description, unzipped):
    """The preset's state (noise generator, motor side) survives get/set and serialization."""
    vr = vr_of(model_description)
    initialize_experiment(slave, vr)
    run(slave, vr, 0, K_SNAPSHOT)
    state = slave.getFMUstate()
    data = slave.serializeFMUstate(state)
    tail = run(slave, vr, K_SNAPSHOT, N)
    # Whole quanta of 10 nm on x.
    assert all(abs(r[0] / 10e-9 - round(r[0] / 10e-9)) < 1e-6 for r in tail)
    slave.setFMUstate(state)
    assert run(slave, vr, K_SNAPSHOT, N) == tail
    slave.freeFMUstate(state)

    other = FMU2Slave(
        guid=model_description.guid,
        unzipDirectory=unzipped,
        modelIdentifier=model_description.coSimulation.modelIdentifier,
        instanceName="fmpy-state-experiment",
    )
    other.instantiate()
    try:
        initialize(other)  # default parameters: the serialized state brings the preset's
        other.setFMUstate(other.deSerializeFMUstate(data))
        assert other.getReal([vr["noise_std"]]) == [0.02]
        assert run(other, vr, K_SNAPSHOT, N) == tail
        # The noise matters: the same run without it differs.
        other.reset()
        initialize_experiment(other, vr, noise_std=0.0)
        run(other, vr, 0, K_SNAPSHOT)
        assert run(other, vr, K_SNAPSHOT, N) != tail
    finally:
        other.freeInstance()


def test_reset_reproduces_the_run(slave, model_description):
    vr = vr_of(model_description)
    initialize(slave)
    first = run(slave, vr, 0, N)
    slave.reset()
    initialize(slave)
    assert run(slave, vr, 0, N) == first


@pytest.mark.parametrize(
    "mangle",
    [
        pytest.param(lambda b: b"", id="empty"),
        pytest.param(lambda b: b[:-1], id="truncated"),
        pytest.param(lambda b: bytes([b[0] ^ 0xFF]) + b[1:], id="wrong-magic"),
        pytest.param(lambda b: bytes((i * 37 + 11) % 256 for i in range(len(b))), id="garbage"),
        pytest.param(lambda b: b + b"\0", id="too-long"),
    ],
)
def test_malformed_serialized_state_raises(slave, model_description, mangle):
    vr = vr_of(model_description)
    initialize(slave)
    run(slave, vr, 0, 10)
    data = slave.serializeFMUstate(slave.getFMUstate())
    with pytest.raises(FMICallException):
        slave.deSerializeFMUstate(mangle(bytes(data)))
