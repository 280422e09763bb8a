#!/usr/bin/env bash
# Install the peer GR(1) tools that benchmarks/compare_peers.py compares with.
#
# omega 0.4.0 goes into its OWN virtual environment (default peers/venv next to
# the repository, override with PEERS_VENV=...), so that its pins never touch
# gr1kit's venv.
# omega solves GR(1) games on `dd` BDDs; we also install dd's CUDD wrapper when
# pip can get a wheel for it, else omega falls back to dd.autoref (pure Python).
#
# slugs and gr1c are C/C++ tools: this script does not build or ship them.
# compare_peers.py uses them only if `slugs` / `gr1c` are on PATH.
set -euo pipefail

PEERS_VENV="${PEERS_VENV:-$(cd "$(dirname "$0")/../.." && pwd)/peers/venv}"
PYTHON="${PYTHON:-python3}"

if [ ! -x "$PEERS_VENV/bin/python" ]; then
    mkdir -p "$(dirname "$PEERS_VENV")"
    "$PYTHON" -m venv "$PEERS_VENV"
fi
"$PEERS_VENV/bin/python" -m pip install --quiet --upgrade pip
"$PEERS_VENV/bin/python" -m pip install --quiet "omega==0.4.0"
# omega 0.4.0 requires dd>=0.5.7; install the release gr1kit uses so the BDD
# library (CUDD through dd.cudd) is the same on both sides of the comparison.
"$PEERS_VENV/bin/python" -m pip install --quiet "dd==0.6.0" || true
"$PEERS_VENV/bin/python" - <<'PY'
import importlib.metadata as md
import omega, dd
try:
    import dd.cudd
    cudd = "dd.cudd available"
except ImportError:
    cudd = "dd.cudd NOT available (omega will use dd.autoref)"
print(f"omega {md.version('omega')}, dd {md.version('dd')}: {cudd}")
PY
for tool in slugs gr1c; do
    if command -v "$tool" >/dev/null 2>&1; then
        echo "$tool: $(command -v "$tool")"
    else
        echo "$tool: not on PATH (skipped by compare_peers.py)"
    fi
done
