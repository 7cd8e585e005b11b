#!/usr/bin/env python3
"""Measures every theta estimator of `pilc` (Prop. P-ILC) on Cases 1, 2, 3 and Case 1 with the
`approx` friction truth, and prints a Markdown table: theta error per component after trials 5
and 10, RMS / max error at trials 5, 6 and 10.

    python3 scripts/estimation_table.py [path/to/pilc] > table.md
"""
import json
import os
import subprocess
import sys
import tempfile

PILC = sys.argv[1] if len(sys.argv) > 1 else "target/release/pilc"
ESTIMATORS = [
    ("paper", None),
    ("motion-rows", None),
    ("filtered", None),
    ("filtered,motion-rows", None),
    ("paper", "physical"),
    ("paper", "nominal:30"),
    ("filtered,motion-rows", "nominal:30"),
    ("filtered,motion-rows", "physical"),
]
CASES = [("1", None), ("2", None), ("3", None), ("1", "approx")]


def run(case, friction, estimator, bounds, out):
    args = [PILC, "run", "--plant", "embedded", "--methods", "prop-pilc", "--out", out, "-q",
            "--overwrite",
            "--estimator", estimator]
    if friction:
        cfg = os.path.join(out + ".toml")
        with open(cfg, "w") as f:
            f.write(f'name = "case{case}-{friction}"\n[plant]\nfriction_model = "{friction}"\n')
        args += ["--config", cfg]
    else:
        args += ["--case", case]
    if bounds:
        args += ["--bounds", bounds]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    print("| case | estimator | theta error after trial 5 [%] | after trial 10 [%] "
          "| RMS 5 / 6 / 10 [um] | max 5 / 6 / 10 [um] |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for case, friction in CASES:
            for k, (est, bounds) in enumerate(ESTIMATORS):
                s = run(case, friction, est, bounds, os.path.join(tmp, f"c{case}{friction}{k}"))
                truth = s["theta_true"]
                trials = {t["trial"]: t for t in s["methods"]["prop-pilc"]["trials"]}

                def err(j):
                    th = trials[j]["theta_next"]
                    return " ".join(f"{100 * (a - b) / b:+.1f}" for a, b in zip(th, truth))

                def fig(key):
                    return " / ".join(f"{1e6 * trials[j][key]:.3f}" for j in (5, 6, 10))

                name = f"{case}" + (f" ({friction})" if friction else "")
                label = est + (f" --bounds {bounds}" if bounds else "")
                print(f"| {name} | {label} | {err(5)} | {err(10)} | {fig('rms_m')} | {fig('max_m')} |")


if __name__ == "__main__":
    main()
