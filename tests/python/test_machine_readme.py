"""The two runnable examples of README.md's "On a real machine" and "Deploying what was
learned" run as written (blocks tagged `sh machine-example` and `sh deploy-example`), in a fresh
folder with `pilc` and `python` on PATH and the packaged FMU where the README says, and print
what the README says they print."""

import os
import re
import subprocess
import sys

from conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")


def block(tag):
    """The body of the README block opened with ```sh <tag>."""
    lines = README.splitlines()
    for n, line in enumerate(lines):
        if line.strip() == f"```sh {tag}":
            body = []
            for inner in lines[n + 1:]:
                if inner.strip() == "```":
                    return "\n".join(body) + "\n"
                body.append(inner)
    raise AssertionError(f"README.md has no ```sh {tag} block")


def run(script, cwd, pilc_bin):
    bindir = cwd / "bin"
    bindir.mkdir(exist_ok=True)
    shim = bindir / "python"
    shim.write_text(f"#!/bin/sh\nexec {sys.executable} \"$@\"\n")
    shim.chmod(0o755)
    env = dict(os.environ, PATH=f"{pilc_bin.parent}:{bindir}:{os.environ['PATH']}")
    out = subprocess.run(["bash", "-euo", "pipefail", "-c", script], cwd=cwd, env=env,
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, f"{script}\n{out.stdout}\n{out.stderr}"
    return out.stdout


def test_readme_machine_and_deploy_examples_run(pilc_bin, fmu_path, tmp_path):
    # No FMU in the working folder: the examples find it beside the pilc on PATH.
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    packaged = pilc_bin.resolve().parent.parent / "fmu" / "BallScrewStage.fmu"
    assert packaged.resolve() == fmu_path.resolve(), "the FMU under test is pilc's packaged one"
    out = run(block("machine-example"), tmp_path, pilc_bin)
    # Trial 6, the first on ref2: the numbers the README quotes.
    rows = {(int(m[0]), m[1]): (float(m[2]), float(m[3]))
            for m in re.findall(r"^\s+(\d+)\s+ref\d\s+(\S+)\s+([\d.]+)\s+([\d.]+)", out, re.M)}
    assert f"{rows[(6, 'prop-pilc')][0]:.3f}" == "0.377", rows
    assert f"{rows[(5, 'prop-pilc')][0]:.3f}" == "0.207", rows
    assert f"{rows[(6, 's-ilc')][0]:.2f}" == "3.81", rows
    assert (tmp_path / "f-ref3.csv").read_text().startswith("t_s,r_m,f_A\n")
    out = run(block("deploy-example"), tmp_path, pilc_bin)
    assert (tmp_path / "ff" / "pilc_feedforward.o").is_file()
    printed = re.findall(r"RMS error [\d.]+ um, max [\d.]+ um", out)
    said = re.search(r"Its last line is `(RMS error [\d.]+ um, max [\d.]+ um)`", README)
    assert said, "README.md says what the deploy example prints"
    assert printed[-1:] == [said[1]], out
