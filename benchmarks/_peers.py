"""Where the peer tools are: the folder ``install_peers.sh`` builds into.

``PEERS_DIR`` (default ``peers/`` next to the repository) holds ``bin/``
with slugs and gr1c and ``venv/`` with omega; a tool not there is looked
for on ``PATH``.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

__all__ = ["PEERS_DIR", "peer_binary"]

REPO = Path(__file__).resolve().parents[1]
PEERS_DIR = Path(os.environ.get("PEERS_DIR") or REPO.parent / "peers")


def peer_binary(name: str) -> str | None:
    """The path of peer program ``name`` (``slugs``, ``gr1c``), or None."""
    built = PEERS_DIR / "bin" / name
    if built.is_file() and os.access(built, os.X_OK):
        return str(built)
    return shutil.which(name)
