#!/usr/bin/env bash
# System packages, installed only where missing (Debian, as root):
#   bash scripts/deps.sh main   what the main job needs to build:
#     libclang-dev  bindgen in fmi-sys (the `fmi` crate that loads FMUs)
#   bash scripts/deps.sh        that and what the tests need too:
#     python3-venv  the .venv for the fmpy cross-tool tests
#     valgrind      the memcheck leak test of the FMU (scripts/valgrind.sh)
#     chromium, chromium-driver  report.html in headless Chromium (tests/python/test_report_browser.py)
set -euo pipefail
case "${1:-test}" in
main) needed=(libclang-dev) ;;
test) needed=(libclang-dev python3-venv valgrind chromium chromium-driver) ;;
*)
    echo "usage: bash scripts/deps.sh [main|test]" >&2
    exit 2
    ;;
esac
missing=()
for pkg in "${needed[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done
if ((${#missing[@]} > 0)); then
    echo "deps: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    sudo_cmd=()
    [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
