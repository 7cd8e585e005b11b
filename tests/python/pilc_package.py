"""What the tests of the Python package `pilc` share: the package itself (installed into .venv
by scripts/test.sh from the wheel it builds; a missing package is a failure, never a skip) and
the CLI's run folders to compare it with."""

import json
import pathlib
import subprocess

import pytest


def import_pilc():
    try:
        import pilc
    except ImportError as e:
        pytest.fail(
            f"the Python package pilc is not installed ({e}): scripts/wheel.sh builds it, "
            "scripts/test.sh installs it into .venv",
            pytrace=False,
        )
    return pilc


def cli_run(pilc_bin: pathlib.Path, out: pathlib.Path, *args: str) -> dict:
    """`pilc run ARGS --out OUT --no-report`: its summary.json."""
    subprocess.run(
        [str(pilc_bin), "run", *args, "--out", str(out), "--no-report", "--quiet"],
        check=True,
        capture_output=True,
    )
    return json.loads((out / "summary.json").read_text())


# What differs between two runs of the same schedule: when they ran and how long they took, and
# the FMU's path (the CLI's is target/fmu's, the package's its bundled copy of that file).
VOLATILE = ("started", "duration_s", "plant")
