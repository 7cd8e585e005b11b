"""pilc's exceptions: one class per kind under pilc.PilcError, with the CLI's messages."""

import subprocess

import pytest

from pilc_package import import_pilc

pilc = import_pilc()


def cli_error(pilc_bin, *args):
    out = subprocess.run([str(pilc_bin), *args], capture_output=True, text=True)
    assert out.returncode == 1
    return out.stderr.strip().removeprefix("error: ")


def test_hierarchy():
    for cls in [pilc.ConfigError, pilc.FmuError, pilc.LearnError, pilc.RunFolderError,
                pilc.SessionError, pilc.IdentifyError, pilc.ReportError, pilc.RunStoppedError]:
        assert issubclass(cls, pilc.PilcError)
        assert cls.__module__ == "pilc"
        assert cls.__doc__
    assert issubclass(pilc.PilcError, Exception)


def test_unknown_case_has_the_clis_message(pilc_bin, tmp_path):
    with pytest.raises(pilc.ConfigError) as e:
        pilc.run(case=7)
    assert str(e.value) == cli_error(pilc_bin, "run", "--case", "7", "--out", str(tmp_path / "o"))


def test_unknown_method_has_the_clis_message(pilc_bin, tmp_path):
    with pytest.raises(pilc.ConfigError) as e:
        pilc.run(case=1, methods=["p-ilc"])
    assert str(e.value) == cli_error(
        pilc_bin, "run", "--methods", "p-ilc", "--out", str(tmp_path / "o")
    )


def test_missing_fmu_has_the_clis_message(pilc_bin, tmp_path):
    missing = tmp_path / "nowhere.fmu"
    with pytest.raises(pilc.FmuError) as e:
        pilc.run(case=1, fmu=missing)
    assert str(e.value) == cli_error(
        pilc_bin, "run", "--fmu", str(missing), "--out", str(tmp_path / "o")
    )


def test_bad_config_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("trial_length = \n")
    with pytest.raises(pilc.ConfigError, match="bad.toml"):
        pilc.run(bad)
    with pytest.raises(pilc.ConfigError, match="contradict"):
        pilc.run(bad, case=1)
    with pytest.raises(TypeError):
        pilc.run(42)


def test_existing_out_folder(tmp_path):
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "x").write_text("")
    with pytest.raises(pilc.RunFolderError, match="already exists"):
        pilc.run(case=1, plant="embedded", methods=["s-ilc"], out=tmp_path / "taken")


def test_plant_and_fmu_contradict():
    with pytest.raises(pilc.ConfigError, match="contradict"):
        pilc.run(case=1, plant="embedded", fmu=pilc.fmu_path())
    with pytest.raises(ValueError, match="plant must be"):
        pilc.run(case=1, plant="fmi")


def test_session_errors(tmp_path):
    with pytest.raises(pilc.SessionError, match="not a pilc session"):
        pilc.Session.open(tmp_path)
