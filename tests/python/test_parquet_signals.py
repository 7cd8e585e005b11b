"""`pilc run --signals parquet` writes files pandas reads: the same frame as the CSV of the same
run, value for value (both formats are exact: Parquet stores the doubles, the CSV their shortest
round-trip text), with `comp_A` (the compensation) as NaN where a method has none.

Needs the pilc binary (`cargo build -p pilc-cli`; PILC_BIN overrides the path) and the FMU."""

import os
import pathlib
import subprocess

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, _target_dir

METHODS = ["s-ilc", "conv-pilc", "prop-pilc"]


@pytest.fixture(scope="session")
def pilc_bin() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("PILC_BIN", str(_target_dir() / "debug" / "pilc")))
    if not path.is_file():
        pytest.fail(f"{path} not found (PILC_BIN); build it with `cargo build -p pilc-cli`")
    return path


def run(pilc_bin, fmu_path, out, signals):
    subprocess.run(
        [pilc_bin, "run", "--fmu", fmu_path, "--trials", "2", "--quiet", "--no-report",
         "--signals", signals, "--out", out],
        check=True, cwd=ROOT, capture_output=True,
    )


def test_pandas_reads_the_parquet_signals_as_the_csv(tmp_path, pilc_bin, fmu_path):
    run(pilc_bin, fmu_path, tmp_path / "csv", "csv")
    run(pilc_bin, fmu_path, tmp_path / "parquet", "parquet")
    for method in METHODS:
        for trial in (1, 2):
            name = pathlib.Path(method) / f"trial{trial:02d}"
            from_csv = pd.read_csv(tmp_path / "csv" / name.with_suffix(".csv"))
            from_parquet = pd.read_parquet(tmp_path / "parquet" / name.with_suffix(".parquet"))
            assert list(from_parquet.columns) == list(from_csv.columns)
            assert len(from_parquet) == 3001
            for column in from_csv.columns:
                a = from_csv[column].to_numpy(dtype=np.float64)
                b = from_parquet[column].to_numpy(dtype=np.float64)
                # Exact: same values, NaN where the other has NaN.
                assert np.array_equal(a, b, equal_nan=True), (method, trial, column)
            has_compensation = method == "prop-pilc"
            assert from_parquet["comp_A"].notna().all() == has_compensation
            assert from_parquet["comp_A"].isna().all() != has_compensation
