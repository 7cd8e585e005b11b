"""The fmpy snippet of README.md runs against the packaged FMU.

The snippet is the first fenced code block whose info string contains `fmpy-snippet`
(e.g. a block opened with three backticks and `python fmpy-snippet`). Its FMU path
"target/fmu/BallScrewStage.fmu" is replaced by the FMU under test. It must print the final
position in um. A README without the block fails this test (it is not skipped)."""

import re
import subprocess
import sys

from conftest import ROOT

README = ROOT / "README.md"
FMU_IN_SNIPPET = "target/fmu/BallScrewStage.fmu"


def extract_snippet(text):
    """The body of the first fenced block tagged fmpy-snippet, or None."""
    lines = text.splitlines()
    for n, line in enumerate(lines):
        m = re.match(r"^\s*(`{3,}|~{3,})(.*)$", line)
        if not m or "fmpy-snippet" not in m.group(2):
            continue
        fence = m.group(1)
        body = []
        for inner in lines[n + 1:]:
            if re.match(r"^\s*" + re.escape(fence[0]) + "{" + str(len(fence)) + r",}\s*$", inner):
                return "\n".join(body) + "\n"
            body.append(inner)
        return None  # unterminated
    return None


def test_extract_snippet_finds_the_tagged_block():
    text = "x\n```python\nnot me\n```\n```python fmpy-snippet\nprint(1)\n```\n"
    assert extract_snippet(text) == "print(1)\n"
    assert extract_snippet("```python\nprint(1)\n```\n") is None


def test_readme_fmpy_snippet_runs(fmu_path, tmp_path):
    assert README.is_file(), f"{README} does not exist: it must carry the fmpy snippet"
    snippet = extract_snippet(README.read_text(encoding="utf-8"))
    assert snippet is not None, (
        "README.md has no fenced code block tagged `fmpy-snippet` "
        "(open it with ```python fmpy-snippet); it must simulate target/fmu/BallScrewStage.fmu "
        "with fmpy and print the final x in um"
    )
    assert FMU_IN_SNIPPET in snippet, f"the snippet does not use {FMU_IN_SNIPPET!r}"
    script = tmp_path / "snippet.py"
    script.write_text(snippet.replace(FMU_IN_SNIPPET, str(fmu_path)), encoding="utf-8")
    proc = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, f"README snippet failed:\n{proc.stdout}\n{proc.stderr}"
    assert re.search(r"[-+]?\d+(\.\d*)?([eE][-+]?\d+)?\s*(um|µm)", proc.stdout), (
        f"the snippet must print the final x in um; it printed:\n{proc.stdout}"
    )
