"""libcosim (the Open Simulation Platform's co-simulation library, through PyPI `libcosimpy`) runs
the packaged FMU: the fourth master, after fmpy, fmi-sim and the `fmi` crate.

libcosim reads the model description with the FMI Library, which ignores FMI 2.0 Enumeration
variables: `friction_model` is declared as an Integer (its Enumeration alias
`friction_model_enum` is what libcosim skips, with a warning), so libcosim can set it.

Closed form: without friction, `J th'' + D th' = K_T i` from rest with i = 1 A gives
x(t) = R K_T / D (t - tau (1 - exp(-t/tau))), tau = J/D. Tolerance 1e-12 m: the FMU's RK4 at its
default 0.2 ms sub-step is ~2e-13 relative off (x reaches 3.9e-2 m, so ~1e-14 m here), while a
current applied one 1 ms step late, or friction left on, moves x by > 1e-6 m.
"""

import math

import numpy as np
import pytest

from conftest import H, N, STOP

J, D, K_T, R = 0.015, 0.1, 0.715, 1.91e-3  # docs/protocol.md section 1 defaults
TOL_X = 1e-12


def closed_form(t):
    tau = J / D
    return R * K_T / D * (t - tau * (1.0 - np.exp(-t / tau)))


def run(fmu_path, integers=(), reals=()):
    """x and T_f every 1 ms over 3 s, and libcosim's view of the variables."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_size=round(H * 1e9))  # ns
    slave = CosimLocalSlave(fmu_path=str(fmu_path), instance_name="stage")
    index = execution.add_local_slave(local_slave=slave)
    variables = {v.name.decode(): v for v in execution.slave_variables(index)}
    for name, value in integers:
        assert execution.integer_initial_value(index, variables[name].reference, value), name
    for name, value in reals:
        assert execution.real_initial_value(index, variables[name].reference, value), name
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer)
    for name in ["x", "T_f"]:
        assert observer.start_time_series(index, variables[name].reference, CosimVariableType.REAL)
    assert execution.simulate_until(round(STOP * 1e9))
    out = {}
    for name in ["x", "T_f"]:
        # From step 1 (t = 1 ms): libcosimpy 0.0.6 trims its result by counting step numbers 0 as
        # unused buffer slots, so a series from step 0 would lose its last sample.
        times, steps, values = observer.time_series_real_samples(
            index, variables[name].reference, from_step=1, sample_count=N + 10
        )
        assert list(steps) == list(range(1, N + 1)), f"{name}: steps {steps[:3]}..{steps[-3:]}"
        out[name] = np.array(values)
        out["time"] = np.array(times) * 1e-9
    return out, variables


def assert_closed_form(res, what):
    t = res["time"]
    assert abs(t[-1] - STOP) < 1e-9, f"{what}: last sample at {t[-1]} s"
    err = np.abs(res["x"] - closed_form(t))
    assert err.max() < TOL_X, f"{what}: max |x - closed form| = {err.max():.3e} m"
    assert np.all(res["T_f"] == 0.0), f"{what}: T_f is not 0"
    assert res["x"][-1] > 0.03, f"{what}: the stage did not move"


def test_friction_model_is_an_integer_libcosim_can_set(fmu_path):
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType

    _, variables = run(fmu_path, integers=[("friction_model", 0)], reals=[("i", 1.0)])
    fm = variables["friction_model"]
    assert fm.type == CosimVariableType.INTEGER.value
    assert fm.causality == CosimVariableCausality.PARAMETER.value
    assert "friction_model_enum" not in variables, "libcosim ignores FMI 2.0 Enumerations"


def test_friction_off_and_one_ampere_gives_the_closed_form(fmu_path):
    res, _ = run(fmu_path, integers=[("friction_model", 0)], reals=[("i", 1.0)])
    assert_closed_form(res, "friction_model = 0 (none)")


def test_zero_coulomb_friction_gives_the_closed_form(fmu_path):
    res, _ = run(fmu_path, reals=[("T_c", 0.0), ("i", 1.0)])  # friction_model stays dahl
    assert_closed_form(res, "T_c = 0 with dahl")


def test_the_setting_takes_effect(fmu_path):
    # With the default Dahl friction (T_c = 3.2 N m > K_T * 1 A) the stage barely moves: the
    # same run is then far from the frictionless closed form, so the two tests above could fail.
    res, _ = run(fmu_path, reals=[("i", 1.0)])
    assert abs(res["x"][-1]) < 1e-5
    assert np.abs(res["x"] - closed_form(res["time"])).max() > 1e-3
    assert np.any(res["T_f"] != 0.0)
