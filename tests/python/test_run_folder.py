"""pilc's run folders as a user loads them: summary.json valid against docs/summary.schema.json,
trial CSVs that pandas reads with units in the column names and file names in trial order."""

import json
import pathlib
import subprocess

import jsonschema
import pandas as pd
import pytest

from conftest import ROOT

SCHEMA = json.loads((ROOT / "docs" / "summary.schema.json").read_text())
HEADER = ["t_s", "r_m", "x_m", "e_m", "f_A", "i_A", "T_f_Nm", "comp_A"]


def run(pilc_bin, cwd, *args, ok=True):
    out = subprocess.run(
        [str(pilc_bin), "run", "--no-report", "-q", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )
    if ok:
        assert out.returncode == 0, out.stderr
    return out


def validate(summary_path: pathlib.Path) -> dict:
    summary = json.loads(summary_path.read_text())
    validator = jsonschema.Draft202012Validator(SCHEMA)
    errors = [f"{list(e.path)}: {e.message}" for e in validator.iter_errors(summary)]
    assert errors == [], errors
    return summary


def test_fmu_run_is_valid_and_names_its_plant(pilc_bin, fmu_path, tmp_path):
    run(pilc_bin, tmp_path, "--case", "2", "--trials", "2", "--fmu", str(fmu_path), "--out", "o")
    s = validate(tmp_path / "o" / "summary.json")
    fmu = s["plant"]["fmu"]
    assert fmu["model_identifier"] == "BallScrewStage"
    assert pathlib.Path(fmu["path"]).is_absolute()
    assert fmu["guid"].startswith("{")
    assert [p["name"] for p in s["theta_parameters"]] == ["J/(R K_T)", "D/(R K_T)", "T_c/K_T"]
    assert [p["unit"] for p in s["theta_parameters"]] == ["A s^2/m", "A s/m", "A"]
    assert s["pilc_version"] and s["started"].endswith("Z") and s["duration_s"] > 0
    assert s["completed"] is True and s["stopped"] is None


def test_cut_short_run_is_valid(pilc_bin, tmp_path):
    # A zero reference makes the P-ILC regressor rank deficient: the run stops in trial 1.
    (tmp_path / "z.toml").write_text(
        'methods = ["s-ilc", "prop-pilc"]\n[references.zero]\nkind = "cosines"\nt_end = 2.0\n'
        'terms = []\n[[schedule]]\nreference = "ref1"\ntrials = 1\n[[schedule]]\n'
        'reference = "zero"\ntrials = 2\n'
    )
    out = run(pilc_bin, tmp_path, "--config", "z.toml", "--plant", "embedded", "--out", "o", ok=False)
    assert out.returncode != 0
    s = validate(tmp_path / "o" / "summary.json")
    assert s["completed"] is False and s["stopped"] == "error"
    assert "rank-deficient" in s["error"]


def test_trial_csvs_load_in_pandas(pilc_bin, tmp_path):
    run(pilc_bin, tmp_path, "--plant", "embedded", "--trials", "12", "--methods",
        "s-ilc,prop-pilc", "--out", "o")
    s = validate(tmp_path / "o" / "summary.json")
    files = sorted(p.name for p in (tmp_path / "o" / "s-ilc").iterdir())
    assert files == [f"trial{j:02d}.csv" for j in range(1, 13)], "names sort in trial order"
    for method, has_comp in [("s-ilc", False), ("prop-pilc", True)]:
        df = pd.read_csv(tmp_path / "o" / method / "trial12.csv")
        assert list(df.columns) == HEADER
        assert all(str(t) == "float64" for t in df.dtypes), df.dtypes
        assert len(df) == 3001
        assert df["t_s"].iloc[-1] == pytest.approx(3.0, abs=1e-12)
        assert df["comp_A"].notna().all() == has_comp
        assert not df["comp_A"].notna().any() or has_comp
        # The CSV holds the run's numbers: the RMS of e_m is summary.json's rms_m (summation
        # order aside: 1e-12 relative).
        rms = float((df["e_m"] ** 2).mean() ** 0.5)
        row = [t for t in s["methods"][method]["trials"] if t["trial"] == 12][0]
        assert rms == pytest.approx(row["rms_m"], rel=1e-12)
