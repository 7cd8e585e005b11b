"""``pilc.run``, ``pilc.Run``, ``pilc.identify`` and ``pilc.fmu_path``."""

from __future__ import annotations

import os

from . import _native
from ._config import config_args, optional_path
from ._progress import bar
from ._session import Session

# typing is imported only by type checkers (it costs `import pilc` a third of its time).
TYPE_CHECKING = False
if TYPE_CHECKING:
    import pathlib
    from typing import Any, Dict, List, Optional, Sequence, Union

    import numpy
    import pandas

    from ._config import ConfigLike

    PathLike = Union[str, "os.PathLike[str]"]


__all__ = ["Run", "Session", "fmu_path", "identify", "run"]

_FMU = "BallScrewStage.fmu"


def fmu_path() -> pathlib.Path:
    """The path of the ball-screw stage FMU (FMI 2.0 co-simulation) this package carries: the
    plant ``pilc.run`` uses by default, and the file to load in fmpy."""
    import pathlib

    path = pathlib.Path(__file__).resolve().with_name(_FMU)
    if not path.is_file():
        raise _native.FmuError(
            f"no FMU bundled at {path}: this pilc was built without its feature bundled-fmu "
            "(which pyproject.toml gives maturin's builds)"
        )
    return path


class Run:
    """The results of ``pilc.run``: every trial of every method, in memory.

    ``summary`` is what ``summary.json`` holds; ``table()``, ``rms()``, ``theta()`` and
    ``signals()`` give its numbers as pandas and numpy objects; ``report(folder)`` writes the
    run folder with report.html and its figures, as ``pilc run --out folder`` does.
    """

    def __init__(self, native: _native.RunResult, folder: Optional[pathlib.Path] = None) -> None:
        self._native = native
        self._summary: Optional[Dict[str, Any]] = None
        #: The run folder ``out=`` wrote, else None.
        self.folder = folder

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<pilc.Run {s['case']}: {', '.join(self.methods)}; "
            f"{self.trials} trials; plant {s['plant']['description']}>"
        )

    @property
    def summary(self) -> Dict[str, Any]:
        """What ``summary.json`` holds (settings, plant, each trial's numbers per method), as a
        dict equal to ``json.load`` of the file ``pilc run`` writes."""
        if self._summary is None:
            import json

            summary: Dict[str, Any] = json.loads(self._native.summary_json())
            self._summary = summary
        return self._summary

    @property
    def methods(self) -> List[str]:
        """The methods that ran, in the order of the settings."""
        return list(self.summary["settings"]["methods"])

    @property
    def trials(self) -> int:
        """Trials that finished for the method with the most."""
        return max((len(m["trials"]) for m in self.summary["methods"].values()), default=0)

    def rms(self, method: str) -> "numpy.ndarray":
        """RMS of the tracking error of each trial of ``method`` (e.g. ``"s-ilc"``,
        ``"conv-pilc"``, ``"prop-pilc"``) [m], in trial order."""
        return self._native.rms(method)

    def theta(self, method: str) -> "numpy.ndarray":
        """The theta ``method`` applied in each trial: an array of trials x components, the
        components named in ``summary["method_parameters"][method]`` (none for S-ILC)."""
        return self._native.theta(method)

    def theta_names(self, method: str) -> List[str]:
        """The names of ``theta(method)``'s columns, as in summary.json."""
        return [p["name"] for p in self.summary["method_parameters"].get(method, [])]

    def table(self) -> "pandas.DataFrame":
        """One row per trial and method: ``trial, reference, method, rms_m, max_m`` and one
        column per theta component (named as in summary.json; NaN where a method has none)."""
        import pandas

        s = self.summary
        names: List[str] = [p["name"] for p in s["theta_parameters"]]
        for m in self.methods:
            names += [n for n in self.theta_names(m) if n not in names]
        rows: Dict[Any, Dict[str, Any]] = {}
        for m in self.methods:
            own = self.theta_names(m)
            for t in s["methods"].get(m, {"trials": []})["trials"]:
                row = {
                    "trial": t["trial"],
                    "reference": t["reference"],
                    "method": m,
                    "rms_m": t["rms_m"],
                    "max_m": t["max_m"],
                }
                theta = t.get("theta_applied") or []
                values = dict(zip(own, theta))
                for n in names:
                    row[n] = values.get(n, float("nan"))
                rows[(t["trial"], self.methods.index(m))] = row
        ordered = [rows[k] for k in sorted(rows)]
        columns = ["trial", "reference", "method", "rms_m", "max_m"] + names
        return pandas.DataFrame(ordered, columns=columns)

    def signals(self, method: str, trial: int) -> "pandas.DataFrame":
        """The signals of ``method``'s trial ``trial`` (1-based), with the trial CSV's columns
        ``t_s, r_m, x_m, e_m, f_A, i_A, T_f_Nm, comp_A`` (``comp_A`` NaN for a method without
        friction compensation). The columns are read-only numpy arrays holding the trial
        loop's own vectors (not copied)."""
        import pandas

        return pandas.DataFrame(self._native.signals(method, trial), copy=False)

    def report(self, folder: PathLike, *, overwrite: bool = False) -> pathlib.Path:
        """Writes the run folder ``folder`` (summary.json, the trial CSVs) with report.html and
        its figures, whole or not at all, as ``pilc run --out folder`` does; returns it.
        ``folder`` must not exist, unless ``overwrite``."""
        return self.write(folder, overwrite=overwrite, report=True)

    def write(
        self, folder: PathLike, *, overwrite: bool = False, report: bool = True
    ) -> pathlib.Path:
        """``report(folder)``; with ``report=False`` without report.html and the figures (as
        ``pilc run --no-report``)."""
        import pathlib

        return pathlib.Path(
            self._native.write(os.fspath(folder), overwrite=overwrite, report=report)
        )


def run(
    config: ConfigLike = None,
    *,
    case: Optional[int] = None,
    fmu: Optional[PathLike] = None,
    plant: Optional[str] = None,
    methods: Optional[Sequence[str]] = None,
    out: Optional[PathLike] = None,
    progress: bool = False,
    overwrite: bool = False,
    report: bool = True,
    jobs: Optional[int] = None,
) -> Run:
    """Runs every trial of a case's schedule for every method, as ``pilc run`` does, with the
    same numbers bitwise; the GIL is released while the trials run.

    config:    a TOML file's path, or a dict with the TOML's keys (see examples/); not with case
    case:      1 (ref1 then ref2, the default), 2 (ref3, ref4) or 3 (micro-motion ref5, ref6)
    fmu:       the plant FMU (default: the bundled one, ``fmu_path()``)
    plant:     ``"fmu"`` (default) or ``"embedded"`` (the model in-process, without FMI)
    methods:   method names, e.g. ``"s-ilc"``, ``"conv-pilc"``, ``"prop-pilc"``, ``"no-ilc"``,
               ``"gradient-ilc"`` (docs/protocol.md has them all; default: the config's)
    out:       also write this run folder, as ``pilc run --out`` (with the report unless
               ``report=False``); it must not exist, unless ``overwrite``
    progress:  a progress bar (tqdm's when installed: terminal and Jupyter; else a line on
               stderr)
    jobs:      threads running methods in parallel (default: the cores); same results for any

    Ctrl-C raises KeyboardInterrupt after the trial under way, with nothing written. A trial
    that fails raises RunStoppedError, whose ``run`` holds the trials before it (and ``out`` is
    written, as the CLI writes it).
    """
    if plant != "embedded" and fmu is None:
        fmu = fmu_path()
    progress_bar = bar(progress)
    try:
        native = _native.run(
            case=case,
            fmu=optional_path(fmu),
            plant=plant,
            methods=None if methods is None else list(methods),
            out=optional_path(out),
            overwrite=overwrite,
            report=report,
            jobs=jobs,
            progress=progress_bar,
            **config_args(config),
        )
    finally:
        if progress_bar is not None:
            progress_bar.close()
    import pathlib

    result = Run(native, None if out is None else pathlib.Path(out))
    error = result.summary.get("error")
    if error is not None:
        e = _native.RunStoppedError(f"{result.summary['case']}: run stopped early: {error}")
        e.run = result  # type: ignore[attr-defined]
        raise e
    return result


def identify(fmu: Optional[PathLike] = None, config: ConfigLike = None) -> Dict[str, Any]:
    """Identifies the axis as ``pilc identify`` does (the paper's Section 2: frequency response
    and rigid model, rolling friction) on the FMU ``fmu`` (default: the bundled one), with the
    config's ``[nominal]``, ``[plant]``, ``[design] ts`` and ``[identify]``; returns what
    ``identified.json`` holds. The GIL is released meanwhile; Ctrl-C raises
    KeyboardInterrupt."""
    import json

    path = fmu_path() if fmu is None else fmu
    identified: Dict[str, Any] = json.loads(
        _native.identify(os.fspath(path), **config_args(config))
    )
    return identified
