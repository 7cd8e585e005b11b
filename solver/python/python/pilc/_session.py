"""``pilc.Session``: a learning session for a machine, in the folder ``pilc init`` and
``pilc step`` write, so that the CLI and Python can take turns on it."""

from __future__ import annotations

import os

from . import _native
from ._config import config_args

# typing is imported only by type checkers (it costs `import pilc` a third of its time).
TYPE_CHECKING = False
if TYPE_CHECKING:
    import pathlib
    from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

    import numpy
    import pandas

    from ._config import ConfigLike

    PathLike = Union[str, "os.PathLike[str]"]
    Measured = Union["numpy.ndarray", "pandas.DataFrame", Sequence[float]]


class Session:
    """A learning session: the machine runs trial ``next_trial`` with ``feedforward(method)``
    of each method, and ``step`` learns from the measured positions and writes the next
    trial's feedforward. Each call reads the folder afresh (``pilc step`` may have moved it
    on)."""

    def __init__(self, folder: PathLike) -> None:
        """Use ``Session.init`` or ``Session.open``."""
        import pathlib

        self.folder = pathlib.Path(folder)

    @classmethod
    def init(
        cls,
        folder: PathLike,
        config: ConfigLike = None,
        *,
        case: Optional[int] = None,
        methods: Optional[Sequence[str]] = None,
        overwrite: bool = False,
    ) -> "Session":
        """Starts a session in ``folder`` (it must not exist, unless ``overwrite``), as
        ``pilc init --out folder`` does: designs the controller and filters, checks eq. (12)
        and writes trial 1's feedforward files, controller.json and the learner's state.
        ``config`` a TOML path or a dict; ``case`` 1 (default), 2 or 3; ``methods`` names."""
        made = _native.session_init(
            os.fspath(folder),
            case=case,
            methods=None if methods is None else list(methods),
            overwrite=overwrite,
            **config_args(config),
        )
        return cls(made)

    @classmethod
    def open(cls, folder: PathLike) -> "Session":
        """Opens the session in ``folder`` (made by ``Session.init`` or ``pilc init``), checking
        its state and the next trial's feedforward files."""
        session = cls(folder)
        session._info()
        return session

    def __repr__(self) -> str:
        info = self._info()
        return (
            f"<pilc.Session {self.folder}: {', '.join(info['methods'])}; "
            f"next trial {info['next_trial']} ({info['next_reference']})>"
        )

    def _info(self) -> Dict[str, Any]:
        info: Dict[str, Any] = _native.session_info(os.fspath(self.folder))
        return info

    @property
    def next_trial(self) -> int:
        """The trial the machine runs next (1-based)."""
        return int(self._info()["next_trial"])

    @property
    def methods(self) -> List[str]:
        """The methods the session learns."""
        return list(self._info()["methods"])

    @property
    def summary(self) -> Optional[Dict[str, Any]]:
        """summary.json of the trials learned so far (None before the first step)."""
        import json

        text = self._info()["summary_json"]
        return None if text is None else json.loads(text)

    def feedforward(self, method: str) -> "pandas.DataFrame":
        """The feedforward of ``method`` for the next trial: columns ``t_s, r_m, f_A`` (the
        file ``trial<jj>/<method>.csv`` of the folder)."""
        import pandas

        columns = _native.session_feedforward(os.fspath(self.folder), method)
        return pandas.DataFrame(columns, copy=False)

    def step(
        self,
        measured: Mapping[str, Measured],
        *,
        reference: Optional[str] = None,
        report: bool = True,
    ) -> Dict[str, float]:
        """Learns from the trial just run, as ``pilc step`` does: ``measured`` maps each method
        to its measured position ``x_m`` [m], a 1-D array over the trial's samples or a
        DataFrame with columns ``t_s, x_m``. Writes the next trial's feedforward files,
        summary.json and (unless ``report=False``) the report; on any error the session is
        unchanged. ``reference`` names the reference of the next trials (default: the
        schedule's). Returns each method's RMS error of the trial [m]."""
        import numpy

        rows = []
        for method, x in measured.items():
            t = None
            if hasattr(x, "columns"):
                frame: Any = x
                t = numpy.asarray(frame["t_s"], dtype=float).tolist()
                x = frame["x_m"]
            values = numpy.asarray(x, dtype=float)
            if values.ndim != 1:
                raise ValueError(f"{method}: x_m must be 1-D, not of shape {values.shape}")
            rows.append((method, values.tolist(), t))
        rms: Dict[str, float] = _native.session_step(
            os.fspath(self.folder), rows, reference=reference, report=report
        )
        return rms
