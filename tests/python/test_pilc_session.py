"""pilc.Session: the folder of `pilc init` / `pilc step`, learned from the trials of a run: its
steps give the run's RMS bitwise, and the CLI and Python take turns on one folder."""

import json
import subprocess

import numpy as np
import pytest

from pilc_package import import_pilc

pilc = import_pilc()

METHODS = ["s-ilc", "conv-pilc", "prop-pilc"]


@pytest.fixture(scope="module")
def run():
    return pilc.run(case=1)


def test_session_learns_as_a_run(run, pilc_bin, tmp_path):
    session = pilc.Session.init(tmp_path / "s", case=1)
    assert session.next_trial == 1 and session.methods == METHODS
    assert session.summary is None
    for j in (1, 2):
        ff = session.feedforward("prop-pilc")
        assert list(ff.columns) == ["t_s", "r_m", "f_A"]
        signals = {m: run.signals(m, j) for m in METHODS}
        # The session's feedforward is the run's for the same trial, bitwise.
        assert np.array_equal(ff["f_A"].to_numpy(), signals["prop-pilc"]["f_A"].to_numpy())
        if j == 1:
            measured = {m: s["x_m"].to_numpy() for m, s in signals.items()}
        else:  # a DataFrame with t_s and x_m, as a machine's log would be
            measured = {m: s[["t_s", "x_m"]] for m, s in signals.items()}
        rms = session.step(measured, report=(j == 2))
        assert rms == {m: run.rms(m)[j - 1] for m in METHODS}
    assert session.next_trial == 3
    assert (tmp_path / "s" / "report.html").is_file()
    # The CLI takes the next turn on the same folder.
    x = tmp_path / "x.csv"
    args = []
    for m in METHODS:
        f = tmp_path / f"{m}.csv"
        s = run.signals(m, 3)
        np.savetxt(f, np.column_stack([s["t_s"], s["x_m"]]), delimiter=",", header="t_s,x_m",
                   comments="", fmt="%.17g")
        args += ["--measured", f"{m}={f}"]
    subprocess.run([str(pilc_bin), "step", str(tmp_path / "s"), "--no-report", *args],
                   check=True, capture_output=True)
    assert session.next_trial == 4
    summary = session.summary
    assert [t["rms_m"] for t in summary["methods"]["prop-pilc"]["trials"]] == \
        run.rms("prop-pilc")[:3].tolist()
    assert not x.exists()


def test_cli_init_python_step(run, pilc_bin, tmp_path):
    subprocess.run([str(pilc_bin), "init", "--case", "1", "--methods", "prop-pilc", "--out",
                    str(tmp_path / "s")], check=True, capture_output=True)
    session = pilc.Session.open(tmp_path / "s")
    assert session.methods == ["prop-pilc"]
    rms = session.step({"prop-pilc": run.signals("prop-pilc", 1)["x_m"]}, report=False)
    assert rms["prop-pilc"] == run.rms("prop-pilc")[0]
    state = json.loads((tmp_path / "s" / "session.json").read_text())
    assert state["next_trial"] == 2


def test_a_rejected_step_changes_nothing(tmp_path):
    session = pilc.Session.init(tmp_path / "s", case=1, methods=["prop-pilc"])
    before = sorted(p.name for p in (tmp_path / "s").rglob("*"))
    with pytest.raises(pilc.SessionError):
        session.step({"prop-pilc": np.zeros(10)})
    with pytest.raises(pilc.SessionError):
        session.feedforward("s-ilc")
    assert sorted(p.name for p in (tmp_path / "s").rglob("*")) == before
    assert session.next_trial == 1
