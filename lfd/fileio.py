"""Writing files whole or not at all, and where lfd keeps its cache."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def atomic_write(path: str | Path, data: bytes | str) -> None:
    """Write `data` beside `path`, then rename it over `path`: a reader (or a process killed midway)
    never sees a torn file.  The file gets the usual permissions (mkstemp's are 0600)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", dir=path.parent)
    with os.fdopen(fd, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


ENV_CACHE = "LFD_CACHE_DIR"


def cache_dir() -> Path:
    """lfd's user cache folder (not created): `$LFD_CACHE_DIR`, else `$XDG_CACHE_HOME/lfd`, else
    `~/.cache/lfd`."""
    if os.environ.get(ENV_CACHE):
        return Path(os.environ[ENV_CACHE]).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg).expanduser() if xdg else Path.home() / ".cache") / "lfd"
