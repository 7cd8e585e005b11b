"""Shared fixtures of the Python cross-tool tests.

The artefacts under test come from the environment (scripts/test.sh sets them):
  BALLSCREW_FMU          the packaged FMU      (default: <repo>/target/fmu/BallScrewStage.fmu)
  BALLSCREW_FMU3         its FMI 3.0 twin      (default: <repo>/target/fmu/fmi3/BallScrewStage.fmu)
  BALLSCREW_TRAJECTORY   the trajectory example (default: <repo>/target/debug/examples/trajectory)
  BALLSCREW_CROSS_CHECK  the cross-check kit folder (default: <target>/cross-check/fmus/2.0/cs/
                         linux64/ballscrew-stage/<workspace version>/BallScrewStage)
  BALLSCREW_FMI_SIM      the fmi-sim binary     (default: <target>/debug/fmi-sim)
  PILC                   the pilc binary        (default: <target>/debug/pilc, built by cargo test)
A missing artefact is a failure, never a skip.
"""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

H = 1e-3  # communication step [s] (docs/protocol.md: Ts = 1 ms)
STOP = 3.0  # trial length [s]
N = 3000  # steps per trial


def _target_dir() -> pathlib.Path:
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        path = pathlib.Path(target)
        return path if path.is_absolute() else ROOT / path
    return ROOT / "target"


def _artefact(var: str, default: pathlib.Path, how: str) -> pathlib.Path:
    path = pathlib.Path(os.environ.get(var, str(default)))
    if not path.is_file():
        pytest.fail(f"{path} not found ({var}); {how}", pytrace=False)
    return path


@pytest.fixture(scope="session")
def fmu_path() -> pathlib.Path:
    return _artefact(
        "BALLSCREW_FMU",
        _target_dir() / "fmu" / "BallScrewStage.fmu",
        "package it with `cargo xtask fmu` (or run bash scripts/test.sh)",
    )


@pytest.fixture(scope="session")
def pilc_bin() -> pathlib.Path:
    return _artefact(
        "PILC",
        _target_dir() / "debug" / "pilc",
        "build it with `cargo build -p pilc-cli`",
    )


@pytest.fixture(scope="session")
def fmu3_path() -> pathlib.Path:
    return _artefact(
        "BALLSCREW_FMU3",
        _target_dir() / "fmu" / "fmi3" / "BallScrewStage.fmu",
        "package it with `cargo xtask fmu` (or run bash scripts/test.sh)",
    )


@pytest.fixture(scope="session")
def trajectory_bin() -> pathlib.Path:
    return _artefact(
        "BALLSCREW_TRAJECTORY",
        _target_dir() / "debug" / "examples" / "trajectory",
        "build it with `cargo build -p ballscrew-model --example trajectory`",
    )


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def unzipped(fmu_path, tmp_path_factory):
    from fmpy import extract

    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu")))


def _workspace_version() -> str:
    import tomllib

    with open(ROOT / "Cargo.toml", "rb") as f:
        return tomllib.load(f)["workspace"]["package"]["version"]


@pytest.fixture(scope="session")
def cross_check_kit() -> pathlib.Path:
    default = (
        _target_dir() / "cross-check" / "fmus" / "2.0" / "cs" / "linux64" / "ballscrew-stage"
        / _workspace_version() / "BallScrewStage"
    )
    path = pathlib.Path(os.environ.get("BALLSCREW_CROSS_CHECK", str(default)))
    if not path.is_dir():
        pytest.fail(
            f"{path} not found (BALLSCREW_CROSS_CHECK); write it with `cargo xtask cross-check`",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def fmi_sim_bin() -> pathlib.Path:
    return _artefact(
        "BALLSCREW_FMI_SIM",
        _target_dir() / "debug" / "fmi-sim",
        "build it with `bash scripts/fmi-sim.sh`",
    )
