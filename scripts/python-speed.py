"""pilc.run(case=1) beside the trial loop of `pilc run --case 1 --no-report`, side by side:
    .venv/bin/python scripts/python-speed.py [PILC_BINARY] [REPEATS]
PILC_BINARY defaults to target/release/pilc; the package is the one installed in the venv, with
its bundled FMU, which the CLI is given too. The CLI's trial loop is summary.json's duration_s
(the schedule from the first trial's start to the last's end). pilc.run is timed as a whole
call (config, the FMU opened, the trials, the results as Python objects), twice: as the first
call of a fresh Python process that imported numpy (the FMU unpacked and checked, which the CLI
does before its trial loop) and as a later call in a process that ran the same FMU before (which reuses the
unpacked FMU). The three are taken in turn, REPEATS times each; prints the medians and the
ratios to the CLI's trial loop (the package's budget: 1.2)."""

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pilc

binary = Path(sys.argv[1] if len(sys.argv) > 1 else "target/release/pilc")
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
fmu = str(pilc.fmu_path())

# numpy is imported first, as in any notebook beside numpy and pandas (the first result array
# would import it otherwise, which is a one-off of Python's, not pilc's).
FIRST_CALL = """
import sys, time
import numpy
import pilc
start = time.perf_counter()
pilc.run(case=1, fmu=sys.argv[1])
print(time.perf_counter() - start)
"""

first_s, later_s, cli_s = [], [], []
pilc.run(case=1, fmu=fmu)
with tempfile.TemporaryDirectory() as tmp:
    for k in range(repeats):
        child = subprocess.run([sys.executable, "-c", FIRST_CALL, fmu], check=True,
                               capture_output=True, text=True)
        first_s.append(float(child.stdout))
        start = time.perf_counter()
        pilc.run(case=1, fmu=fmu)
        later_s.append(time.perf_counter() - start)
        out = Path(tmp) / f"run{k}"
        subprocess.run([str(binary), "run", "--case", "1", "--fmu", fmu, "--no-report",
                        "--quiet", "--out", str(out)], check=True, capture_output=True)
        cli_s.append(json.loads((out / "summary.json").read_text())["duration_s"])
first, later, cli = (statistics.median(v) for v in (first_s, later_s, cli_s))
print(f"pilc run --case 1 --no-report, trials:   {cli * 1e3:8.1f} ms (median of {repeats})")
print(f"pilc.run(case=1), fresh process:         {first * 1e3:8.1f} ms  ratio {first / cli:5.2f}")
print(f"pilc.run(case=1), FMU run before:        {later * 1e3:8.1f} ms  ratio {later / cli:5.2f}")
