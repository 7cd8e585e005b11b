"""The package's type stubs and annotations (py.typed, _native.pyi): mypy --strict accepts the
package and a user's code calling its API, and rejects a call of the wrong type."""

import pathlib
import subprocess
import sys

from pilc_package import import_pilc

pilc = import_pilc()

USER_CODE = '''
import pathlib
from typing import Dict, List
import numpy
import pandas
import pilc

run: pilc.Run = pilc.run(case=1, methods=["prop-pilc"], progress=True)
rms: numpy.ndarray = run.rms("prop-pilc")
theta: numpy.ndarray = run.theta("prop-pilc")
table: pandas.DataFrame = run.table()
signals: pandas.DataFrame = run.signals("prop-pilc", 1)
folder: pathlib.Path = run.report("out")
path: pathlib.Path = pilc.fmu_path()
identified: Dict[str, object] = pilc.identify(path, {"design": {"ts": 0.001}})
session = pilc.Session.init("s", case=1)
ff: pandas.DataFrame = session.feedforward("prop-pilc")
step: Dict[str, float] = session.step({"prop-pilc": signals["x_m"].to_numpy()})
methods: List[str] = pilc.Session.open("s").methods
version: str = pilc.__version__
try:
    pilc.run(case=4)
except pilc.ConfigError as e:
    message: str = str(e)
'''


def mypy(*args: str, cwd: pathlib.Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--cache-dir=/dev/null",
         *args],
        capture_output=True, text=True, cwd=cwd,
    )


def test_mypy_accepts_the_package_and_its_use(tmp_path):
    package = pathlib.Path(pilc.__file__).parent
    assert (package / "py.typed").is_file() and (package / "_native.pyi").is_file()
    (tmp_path / "user.py").write_text(USER_CODE)
    out = mypy("-p", "pilc", cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    out = mypy("user.py", cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_rejects_a_wrong_call(tmp_path):
    (tmp_path / "wrong.py").write_text("import pilc\npilc.run(case='one')\n")
    out = mypy("wrong.py", cwd=tmp_path)
    assert out.returncode == 1 and "case" in out.stdout, out.stdout
