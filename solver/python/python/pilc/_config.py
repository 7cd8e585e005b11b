"""How the Python arguments reach the extension module: a config as a TOML path or a dict."""

from __future__ import annotations

import os
from collections.abc import Mapping as _Mapping

# typing is imported only by type checkers (it costs `import pilc` a third of its time).
TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any, Dict, Mapping, Optional, Union

    ConfigLike = Union[str, "os.PathLike[str]", Mapping[str, Any], None]


def config_args(config: ConfigLike) -> Dict[str, Any]:
    """The native keyword arguments of ``config``: a TOML file's path, or a dict with the TOML's
    keys (passed on as JSON text), or nothing (the defaults)."""
    if config is None:
        return {}
    if isinstance(config, _Mapping):
        import json

        return {"config_json": json.dumps(dict(config))}
    if isinstance(config, (str, os.PathLike)):
        return {"config_path": os.fspath(config)}
    raise TypeError(f"config must be a TOML path or a dict, not {type(config).__name__}")


def optional_path(path: Union[str, "os.PathLike[str]", None]) -> Optional[str]:
    """``path`` as a string, or None."""
    return None if path is None else os.fspath(path)
