#!/usr/bin/env python3
"""Measures bases and estimators of Prop. P-ILC on Case 1 of the experiment preset and of the
ideal stage (docs/estimation.md, "The experiment preset"), and prints a Markdown table: RMS
after trials 5 and 10 against the paper's P-ILC on the same plant, T_c/K_T error after trial
10, claims 1 and 2, S-ILC's RMS at trials 6, 7 and 10.

    python3 scripts/experiment_table.py [path/to/pilc] > table.md

Every run is `pilc run --plant embedded` (bitwise the FMU's results, `solver/pilc/tests/it/
fmu_plant.rs`) with a config written here.
"""
import json
import os
import subprocess
import sys
import tempfile

PILC = sys.argv[1] if len(sys.argv) > 1 else "target/release/pilc"
PAPER = '["r_ddot", "r_dot", "b_rf"]'
RIPPLE = ('["r_ddot", "r_dot", "b_rf", { fn = "b_rf_sin", lambda = 2e-3 }, '
          '{ fn = "b_rf_cos", lambda = 2e-3 }]')
# (label, prop-pilc bases, [estimator] lines)
DAHL = ('["r_ddot", "r_dot", "b_dahl", { fn = "b_rf_sin", lambda = 2e-3 }, '
        '{ fn = "b_rf_cos", lambda = 2e-3 }]')
DAHL_ONLY = '["r_ddot", "r_dot", "b_dahl"]'
VARIANTS = [
    ("paper: [r_ddot, r_dot, b_rf], paper LS", PAPER, ""),
    ("paper bases, average", PAPER, "average = true"),
    ("paper bases, filtered,motion-rows", PAPER, "filtered = true\nmotion_rows = true"),
    ("+ b_rf sin/cos (2 mm), paper LS", RIPPLE, ""),
    ("+ b_rf sin/cos, average", RIPPLE, "average = true"),
    ("+ b_rf sin/cos, filtered,motion-rows", RIPPLE, "filtered = true\nmotion_rows = true"),
    ("+ b_rf sin/cos, filtered,motion-rows,average", RIPPLE,
     "filtered = true\nmotion_rows = true\naverage = true"),
    ("[r_ddot, r_dot, b_dahl], paper LS", DAHL_ONLY, ""),
    ("b_dahl + sin/cos, paper LS", DAHL, ""),
    ("b_dahl + sin/cos, average", DAHL, "average = true"),
    ("b_dahl + sin/cos, filtered,motion-rows", DAHL, "filtered = true\nmotion_rows = true"),
    ("b_dahl + sin/cos, filtered,motion-rows,average", DAHL,
     "filtered = true\nmotion_rows = true\naverage = true"),
]
PLANTS = [("experiment", 'preset = "experiment"'), ("ideal", "")]


def run(tmp, plant, plant_lines, k, bases, estimator):
    name = f"{plant}{k}"
    cfg = os.path.join(tmp, name + ".toml")
    with open(cfg, "w") as f:
        f.write(f'name = "{name}"\n[plant]\n{plant_lines}\n[bases]\nprop-pilc = {bases}\n'
                f'[estimator]\n{estimator}\n')
    out = os.path.join(tmp, name)
    subprocess.run([PILC, "run", "--plant", "embedded", "--config", cfg, "--out", out, "-q",
                    "--no-report"], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def by_trial(s, method):
    return {t["trial"]: t for t in s["methods"][method]["trials"]}


def claims(s):
    p, c, si = (by_trial(s, m) for m in ("prop-pilc", "conv-pilc", "s-ilc"))
    c1 = all(c[j][k] >= 3 * p[j][k] for j in (5, 10) for k in ("rms_m", "max_m"))
    c2 = (all(p[6][k] <= 2 * p[5][k] for k in ("rms_m", "max_m"))
          and si[6]["rms_m"] >= 3 * si[5]["rms_m"])
    return c1, c2


def main():
    print("| plant | Prop. P-ILC bases, estimator | RMS 5 / 10 [um] | vs paper's P-ILC 5 / 10 "
          "| T_c/K_T error after 10 [%] | claims 1, 2 | S-ILC RMS 5 / 6 / 7 / 10 [um] |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for plant, lines in PLANTS:
            base = None
            for k, (label, bases, est) in enumerate(VARIANTS):
                s = run(tmp, plant, lines, k, bases, est)
                p = by_trial(s, "prop-pilc")
                si = by_trial(s, "s-ilc")
                rms = (p[5]["rms_m"], p[10]["rms_m"])
                base = base or rms
                tc_true = s["theta_true"][2]
                tc = p[10]["theta_next"][2]
                c1, c2 = claims(s)
                yes = lambda b: "yes" if b else "no"
                print(f"| {plant} | {label} | {1e6 * rms[0]:.3f} / {1e6 * rms[1]:.3f} "
                      f"| {rms[0] / base[0]:.3f}x / {rms[1] / base[1]:.3f}x "
                      f"| {100 * (tc - tc_true) / tc_true:+.2f} | {yes(c1)}, {yes(c2)} "
                      f"| " + " / ".join(f"{1e6 * si[j]['rms_m']:.3f}" for j in (5, 6, 7, 10))
                      + " |")


if __name__ == "__main__":
    main()
