"""What fmpy reads from modelDescription.xml: units, display units, ranges, the enumeration."""

import math

# docs/protocol.md section 1 defaults.
DEFAULTS = {
    "J": 0.015,
    "D": 0.1,
    "K_T": 0.715,
    "R": 1.91e-3,
    "T_c": 3.2,
    "x_region": 10e-6,
    "x_mu": 5e-6,
}

UNITS = {
    "i": "A",
    "T_ext": "N.m",
    "x": "m",
    "v": "m/s",
    "T_f": "N.m",
    "T_c": "N.m",
    "x_region": "m",
    "x_mu": "m",
}


def variables(md):
    return {v.name: v for v in md.modelVariables}


def attr(v, name):
    """An attribute of the variable, or of its declared type when the variable has none."""
    value = getattr(v, name, None)
    if value is None and v.declaredType is not None:
        value = getattr(v.declaredType, name, None)
    return value


def test_variables_causality_and_variability(model_description):
    vs = variables(model_description)
    for name in ["i", "T_ext"]:
        assert vs[name].causality == "input", name
    for name in ["x", "v", "T_f"]:
        assert vs[name].causality == "output", name
    for name in list(DEFAULTS) + ["friction_model"]:
        assert vs[name].causality == "parameter", name
        assert vs[name].variability == "fixed", name
    assert float(vs["T_ext"].start) == 0.0


def test_parameter_defaults(model_description):
    vs = variables(model_description)
    for name, want in DEFAULTS.items():
        assert vs[name].type == "Real", name
        assert float(vs[name].start) == want, f"start of {name}"


def test_units(model_description):
    vs = variables(model_description)
    for name, unit in UNITS.items():
        assert attr(vs[name], "unit") == unit, f"unit of {name}"
    units = {u.name: u for u in model_description.unitDefinitions}
    for name in set(UNITS.values()) | {attr(v, "unit") for v in vs.values() if attr(v, "unit")}:
        assert name in units, f"unit {name} used but not in <UnitDefinitions>"
    m = units["m"]
    assert m.baseUnit is not None and m.baseUnit.m == 1, "m must have base unit m=1"
    display = {d.name: d for d in m.displayUnits}
    assert "mm" in display and "um" in display, f"display units of m: {sorted(display)}"
    assert math.isclose(display["mm"].factor, 1e3) and display["mm"].offset == 0
    assert math.isclose(display["um"].factor, 1e6) and display["um"].offset == 0


def test_min_max_where_set(model_description):
    checked = 0
    for v in model_description.modelVariables:
        lo, hi = attr(v, "min"), attr(v, "max")
        if lo is None and hi is None:
            continue
        checked += 1
        lo = -math.inf if lo is None else float(lo)
        hi = math.inf if hi is None else float(hi)
        assert lo <= hi, f"{v.name}: min {lo} > max {hi}"
        if v.start is not None and v.type in ("Real", "Integer", "Enumeration"):
            assert lo <= float(v.start) <= hi, f"{v.name}: start {v.start} outside [{lo}, {hi}]"
    # The positive physical parameters have a lower bound of at least 0 where one is given.
    for name in DEFAULTS:
        lo = attr(variables(model_description)[name], "min")
        if lo is not None:
            assert float(lo) >= 0.0, f"{name}: min {lo} < 0"
    assert checked > 0, "no variable has a min or max"


def test_friction_model_is_an_integer_with_an_enumeration_alias(model_description):
    """friction_model: an Integer (every master can set it; libcosim ignores FMI 2.0
    Enumerations) whose values are listed in its description, and friction_model_enum, its
    Enumeration alias on the same value reference that names the values."""
    vs = variables(model_description)
    fm = vs["friction_model"]
    assert fm.type == "Integer"
    assert (int(fm.min), int(fm.max), int(fm.start)) == (0, 2, 1), "0..2, default dahl"
    assert "(0 = none, 1 = dahl, 2 = approx)" in fm.description, fm.description
    alias = vs["friction_model_enum"]
    assert alias.type == "Enumeration"
    assert alias.valueReference == fm.valueReference, "an alias shares the value reference"
    assert alias.causality == "calculatedParameter" and alias.start is None
    t = alias.declaredType
    assert t is not None and t.type == "Enumeration", "the alias needs an enumeration type"
    items = {item.name: int(item.value) for item in t.items}
    assert items == {"none": 0, "dahl": 1, "approx": 2}
    # No other variable shares the value reference.
    shared = [v.name for v in model_description.modelVariables if v.valueReference == fm.valueReference]
    assert sorted(shared) == ["friction_model", "friction_model_enum"]


def test_capabilities_and_default_experiment(model_description):
    cs = model_description.coSimulation
    assert cs.modelIdentifier == "BallScrewStage"
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    de = model_description.defaultExperiment
    assert float(de.startTime) == 0.0
    assert float(de.stopTime) == 3.0
    assert float(de.stepSize) == 1e-3
