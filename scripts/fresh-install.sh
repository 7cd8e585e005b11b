#!/usr/bin/env bash
# `pip install ./solver/python` as a user does it, on a fresh clone: clones this repository's
# HEAD into a temporary folder, makes a fresh venv there, installs the package (maturin, numpy
# and pandas from PyPI; everything compiled from scratch, the FMU packaged by the crate's build
# script) and checks that the installed pilc carries its FMU and runs Case 1 on it. Prints how
# long the install took. Slow (a cold release build, the FMU's too: 36 minutes on 2 cores shared
# with other builds, 16 minutes of CPU), so not part of scripts/test.sh.
#   bash scripts/fresh-install.sh          # KEEP=1 keeps the folder (its path is printed)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="$(mktemp -d)"
if [[ "${KEEP:-}" != 1 ]]; then
    trap 'rm -rf "$dir"' EXIT
fi
echo "fresh-install.sh: in $dir" >&2
git clone --quiet "$ROOT" "$dir/pilc"
cd "$dir/pilc"
# The clone's own target folder: nothing of this checkout's builds is reused.
unset CARGO_TARGET_DIR
python3 -m venv "$dir/venv"
"$dir/venv/bin/python" -m pip install --quiet --upgrade pip
start=$SECONDS
"$dir/venv/bin/python" -m pip install --quiet ./solver/python
took=$((SECONDS - start))
cd "$dir"
"$dir/venv/bin/python" - <<'PY'
import zipfile

import pilc

fmu = pilc.fmu_path()
with zipfile.ZipFile(fmu) as z:
    assert "modelDescription.xml" in z.namelist(), z.namelist()
run = pilc.run(case=1)
assert len(run.rms("prop-pilc")) == run.trials > 0
print(f"pilc {pilc.__version__}: {fmu}; Case 1: {run.trials} trials")
PY
echo "pip install ./solver/python: ${took} s"
