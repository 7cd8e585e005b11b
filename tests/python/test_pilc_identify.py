"""pilc.identify: what `pilc identify` writes into identified.json, bitwise."""

import json
import subprocess

from pilc_package import import_pilc

pilc = import_pilc()


def test_identify_is_the_clis(pilc_bin, tmp_path):
    fmu = pilc.fmu_path()
    subprocess.run([str(pilc_bin), "identify", "--fmu", str(fmu), "--out", str(tmp_path / "id"),
                    "--quiet"], check=True, capture_output=True)
    cli = json.loads((tmp_path / "id" / "identified.json").read_text())
    ours = pilc.identify(fmu)
    assert set(ours) == set(cli)
    for key in cli:
        if key not in ("started", "duration_s"):
            assert ours[key] == cli[key], key
