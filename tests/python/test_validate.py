"""fmpy's own validation of the packaged FMU (schema, variables, units, ModelStructure)."""

from fmpy.validation import validate_fmu


def test_validate_fmu_reports_no_problem(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy.validation.validate_fmu:\n" + "\n".join(problems)
