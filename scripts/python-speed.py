"""pilc.run(case=1) beside the trial loop of `pilc run --case 1 --no-report`, side by side:
    .venv/bin/python scripts/python-speed.py [PILC_BINARY] [REPEATS]
PILC_BINARY defaults to target/release/pilc; the package is the one installed in the venv, with
its bundled FMU, which the CLI is given too. The CLI's trial loop is summary.json's duration_s
(the schedule from the first trial's start to the last's end); pilc.run's is the whole call
(with the FMU's unpacking and checks, which the CLI does before its trial loop) and its own
duration_s. Prints the medians and their ratio (the package's budget: 1.2)."""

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

python_s, python_loop_s, cli_s = [], [], []
with tempfile.TemporaryDirectory() as tmp:
    for k in range(repeats):
        start = time.perf_counter()
        run = pilc.run(case=1, fmu=fmu)
        python_s.append(time.perf_counter() - start)
        python_loop_s.append(run.summary["duration_s"])
        out = Path(tmp) / f"run{k}"
        subprocess.run([str(binary), "run", "--case", "1", "--fmu", fmu, "--no-report",
                        "--quiet", "--out", str(out)], check=True, capture_output=True)
        cli_s.append(json.loads((out / "summary.json").read_text())["duration_s"])
py, cli = statistics.median(python_s), statistics.median(cli_s)
print(f"pilc.run(case=1):                        {py * 1e3:8.1f} ms (median of {repeats})")
print(f"pilc run --case 1 --no-report, trials:   {cli * 1e3:8.1f} ms (median of {repeats})")
loop = statistics.median(python_loop_s)
print(f"pilc.run(case=1), its trials:            {loop * 1e3:8.1f} ms (median of {repeats})")
print(f"ratio, whole call / CLI's trials:        {py / cli:8.2f}")
print(f"ratio, trials / CLI's trials:            {loop / cli:8.2f}")
