#!/usr/bin/env bash
# Creates .venv at the repository root (idempotent) and installs the pinned requirements of the
# Python cross-tool tests (tests/python/requirements.txt). Quiet unless something goes wrong.
#   bash scripts/venv.sh            # then: .venv/bin/python -m pytest tests/python -q
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
REQ="$ROOT/tests/python/requirements.txt"
STAMP="$VENV/.requirements.sha256"

want="$(sha256sum "$REQ" | cut -d' ' -f1)"
if [[ -x "$VENV/bin/python" ]] && [[ -f "$STAMP" ]] && [[ "$(cat "$STAMP")" == "$want" ]] \
    && "$VENV/bin/python" -c 'import fmpy, pytest, numpy, scipy' 2>/dev/null; then
    exit 0 # already set up with these requirements
fi

if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/python" -m pip --version >/dev/null 2>&1; then
    rm -rf "$VENV"
    made=""
    for py in python3 /usr/bin/python3; do
        if command -v "$py" >/dev/null 2>&1 && "$py" -m venv "$VENV" >/dev/null 2>&1 \
            && "$VENV/bin/python" -m pip --version >/dev/null 2>&1; then
            made="$py"
            break
        fi
        rm -rf "$VENV"
    done
    if [[ -z "$made" ]]; then
        echo "venv.sh: cannot create $VENV with python3 -m venv (on Debian: apt-get install python3-venv)" >&2
        exit 1
    fi
fi

export PIP_DISABLE_PIP_VERSION_CHECK=1
"$VENV/bin/python" -m pip install --quiet --requirement "$REQ"
echo "$want" >"$STAMP"
