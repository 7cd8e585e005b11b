"""pilc.run and pilc.Run: the results, their types and shapes, and bitwise equality with
`pilc run` (summary.json) for Cases 1 to 3."""

import filecmp
import json

import numpy as np
import pandas as pd
import pytest

from pilc_package import VOLATILE, cli_run, import_pilc

pilc = import_pilc()


@pytest.fixture(scope="module")
def case1():
    return pilc.run(case=1)


@pytest.mark.parametrize("case", [1, 2, 3])
def test_summary_is_bitwise_the_clis(case, pilc_bin, tmp_path):
    fmu = pilc.fmu_path()
    cli = cli_run(pilc_bin, tmp_path / "cli", "--case", str(case), "--fmu", str(fmu))
    ours = pilc.run(case=case, fmu=fmu).summary
    assert cli["plant"]["fmu"]["guid"] == ours["plant"]["fmu"]["guid"]
    for key in cli:
        if key not in VOLATILE:
            # Exact: JSON's shortest round-trip numbers parse to the very doubles.
            assert ours[key] == cli[key], key
    assert set(ours) == set(cli)
    for method, trials in ours["methods"].items():
        rms = np.array([t["rms_m"] for t in cli["methods"][method]["trials"]])
        assert np.array_equal(rms, pilc.run(case=case, fmu=fmu, methods=[method]).rms(method))
        assert len(trials["trials"]) > 0


def test_out_writes_the_clis_run_folder(pilc_bin, tmp_path):
    fmu = pilc.fmu_path()
    cli_run(pilc_bin, tmp_path / "cli", "--case", "1", "--fmu", str(fmu))
    run = pilc.run(case=1, fmu=fmu, out=tmp_path / "py", report=False)
    assert run.folder == tmp_path / "py"
    ours = sorted(p.relative_to(tmp_path / "py") for p in (tmp_path / "py").rglob("*"))
    theirs = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*"))
    assert ours == theirs
    csvs = [p for p in ours if p.suffix == ".csv"]
    assert len(csvs) == 30  # 10 trials x 3 methods
    match, mismatch, errors = filecmp.cmpfiles(tmp_path / "cli", tmp_path / "py", csvs, shallow=False)
    assert (mismatch, errors) == ([], [])
    written = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert written["methods"] == run.summary["methods"]


def test_report_writes_report_html(case1, tmp_path):
    folder = case1.report(tmp_path / "rep")
    assert (folder / "report.html").is_file()
    assert any((folder / "figures").glob("*.svg"))
    with pytest.raises(pilc.RunFolderError, match="already exists"):
        case1.report(tmp_path / "rep")


def test_rms_and_theta(case1):
    s = case1.summary
    for m in ["s-ilc", "conv-pilc", "prop-pilc"]:
        rows = s["methods"][m]["trials"]
        rms = case1.rms(m)
        assert rms.dtype == np.float64 and rms.shape == (10,)
        assert rms.tolist() == [t["rms_m"] for t in rows]
        theta = case1.theta(m)
        k = len(s["method_parameters"].get(m, []))
        assert theta.shape == (10, k)
        if k:
            assert theta.tolist() == [t["theta_applied"] for t in rows]
    assert case1.theta_names("prop-pilc") == ["J/(R K_T)", "D/(R K_T)", "T_c/K_T"]
    assert case1.theta("s-ilc").shape == (10, 0)


def test_table(case1):
    t = case1.table()
    assert list(t.columns) == [
        "trial", "reference", "method", "rms_m", "max_m", "J/(R K_T)", "D/(R K_T)", "T_c/K_T",
    ]
    assert len(t) == 30
    assert t["method"].tolist()[:3] == ["s-ilc", "conv-pilc", "prop-pilc"]
    prop = t[t["method"] == "prop-pilc"]
    assert prop["rms_m"].to_numpy().tolist() == case1.rms("prop-pilc").tolist()
    assert prop["T_c/K_T"].to_numpy().tolist() == case1.theta("prop-pilc")[:, 2].tolist()
    assert t[t["method"] == "s-ilc"]["J/(R K_T)"].isna().all()
    assert t[t["method"] == "conv-pilc"]["T_c/K_T"].isna().all()


def test_signals_are_the_trial_loops_arrays(case1):
    s = case1.signals("prop-pilc", 3)
    assert isinstance(s, pd.DataFrame)
    assert list(s.columns) == ["t_s", "r_m", "x_m", "e_m", "f_A", "i_A", "T_f_Nm", "comp_A"]
    assert len(s) == 3001
    raw = case1._native.signals("prop-pilc", 3)
    # numpy-backed without a copy: the frame's columns are the arrays the trial loop filled.
    for name in s.columns:
        assert np.shares_memory(s[name].to_numpy(), raw[name]), name
        assert not raw[name].flags.writeable
    assert np.array_equal(s["e_m"], s["r_m"] - s["x_m"])
    assert np.isnan(case1.signals("s-ilc", 1)["comp_A"]).all()
    rms = np.sqrt(np.mean(s["e_m"].to_numpy() ** 2))
    assert rms == pytest.approx(case1.rms("prop-pilc")[2], rel=1e-12)  # summation order only


def test_config_dict_and_toml_path(tmp_path):
    text = 'name = "short"\n[[schedule]]\nreference = "ref1"\ntrials = 2\n'
    path = tmp_path / "short.toml"
    path.write_text(text)
    from_file = pilc.run(path, plant="embedded", methods=["prop-pilc"])
    from_dict = pilc.run(
        {"name": "short", "schedule": [{"reference": "ref1", "trials": 2}]},
        plant="embedded",
        methods=["prop-pilc"],
    )
    assert from_file.summary["case"] == "short"
    assert from_file.rms("prop-pilc").tolist() == from_dict.rms("prop-pilc").tolist()
    assert from_dict.summary["plant"]["fmu"] is None


def test_progress_calls_tqdm(capsys):
    pilc.run(case=1, plant="embedded", methods=["s-ilc"], progress=True)
    err = capsys.readouterr().err
    assert "10/10" in err


def test_version_is_the_clis(pilc_bin):
    import subprocess

    out = subprocess.run([str(pilc_bin), "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["pilc", pilc.__version__]


def test_a_run_reuses_the_fmu_only_while_the_file_is_the_same(tmp_path):
    # The second run of a file reuses the first's unpacked FMU (the bitwise tests above run
    # one file many times); a file rewritten in place is opened afresh: here it is no FMU at
    # all any more, which only a fresh open can tell.
    fmu = tmp_path / "Stage.fmu"
    fmu.write_bytes(pilc.fmu_path().read_bytes())
    first = pilc.run(case=1, fmu=fmu, methods=["s-ilc"]).rms("s-ilc")
    assert np.array_equal(first, pilc.run(case=1, fmu=fmu, methods=["s-ilc"]).rms("s-ilc"))
    fmu.write_bytes(b"not a zip archive")
    with pytest.raises(pilc.FmuError, match="is not a loadable FMU"):
        pilc.run(case=1, fmu=fmu, methods=["s-ilc"])
