"""Numba's on-disk cache, keyed by the package's source.

Numba invalidates a cached kernel only when the file that defines it changes;
the time loops (solver/explicit/kernel.py, solver/reduced/kernel.py) inline
the contact law (contact/law.py), the force signal (excitation/signals.py)
and the record's channel layout and energy columns (record/schema.py), whose
edits would otherwise be ignored.  The cache therefore lives in a directory
named after a hash of the source files of the packages they compile from
(contact/, excitation/, record/, solver/): any change there compiles afresh,
edits elsewhere keep the cache.  A user's own
``NUMBA_CACHE_DIR`` is respected.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: the packages whose functions and constants the compiled kernels take in
COMPILED = ("contact", "excitation", "record", "solver")


def source_hash() -> str:
    root = Path(__file__).parent
    h = hashlib.sha256()
    files = [p for d in COMPILED for p in (root / d).rglob("*.py")] + [Path(__file__)]
    for p in sorted(files):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    path = base / "slipdamp" / f"numba-{source_hash()}"
    import numba.core.config as config

    config.CACHE_DIR = str(path)
