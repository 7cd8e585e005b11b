"""pilc from Python: iterative learning control (S-ILC, conventional and proposed P-ILC) of a
ball-screw feed axis through FMI, the same learner and numbers as the ``pilc`` CLI.

>>> import pilc
>>> run = pilc.run(case=1)                 # every trial of Case 1 on the bundled FMU
>>> run.rms("prop-pilc")                   # numpy array: RMS error per trial [m]
>>> run.table()                            # pandas DataFrame: one row per trial and method

``pilc.fmu_path()`` is the FMU the package carries (load it in fmpy). ``pilc.Session`` is a
learning session for a machine (the folder of ``pilc init`` / ``pilc step``);
``pilc.identify`` the identification of ``pilc identify``. Errors are ``pilc.PilcError``.
numpy and pandas are imported when a result needs them, not by ``import pilc``.
"""

from ._native import (
    ConfigError,
    FmuError,
    IdentifyError,
    LearnError,
    PilcError,
    ReportError,
    RunFolderError,
    RunStoppedError,
    SessionError,
    __version__,
)
from ._api import Run, Session, fmu_path, identify, run

import atexit as _atexit

from . import _native

# A run keeps the FMU it unpacked for the next run of the same file; at exit it goes.
_atexit.register(_native.release_fmus)

__all__ = [
    "ConfigError",
    "FmuError",
    "IdentifyError",
    "LearnError",
    "PilcError",
    "ReportError",
    "Run",
    "RunFolderError",
    "RunStoppedError",
    "Session",
    "SessionError",
    "__version__",
    "fmu_path",
    "identify",
    "run",
]
