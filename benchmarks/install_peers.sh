#!/usr/bin/env bash
# Install the peer GR(1) tools that benchmarks/compare_peers.py compares with,
# all outside the repository, under PEERS_DIR (default: peers/ next to the
# repository):
#
#   PEERS_DIR/venv    omega 0.4.0 and dd in a virtual environment of their own
#                     (PEERS_VENV=... overrides), so that omega's pins never
#                     touch gr1kit's venv; dd's CUDD wrapper when pip has it.
#   PEERS_DIR/bin     slugs and gr1c, built from source trees you give:
#
#     bash benchmarks/install_peers.sh --slugs SLUGS_TREE --gr1c GR1C_TREE
#
# SLUGS_TREE is a checkout of VerifiableRobotics/slugs (it bundles CUDD 3.0.0
# in lib/cudd-3.0.0; building it needs a C++ compiler and Boost's headers,
# Debian's libboost-dev).  GR1C_TREE is a checkout of tulip-control/gr1c (it
# needs flex, bison and CUDD 3.0.0 in extern/: its build-deps.sh builds that
# from extern/src/cudd-3.0.0, taken here from --cudd CUDD_TREE, by default
# the copy bundled with slugs).  Each tree is copied into PEERS_DIR/build
# first, so the trees you give are left as they are.  A tool whose tree is
# not given is not built (one already in PEERS_DIR/bin stays).
# compare_peers.py finds the tools in PEERS_DIR/bin, else on PATH.
set -euo pipefail

usage() {
    sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'
}

REPO="$(cd "$(dirname "$0")/.." && pwd)"
PEERS_DIR="${PEERS_DIR:-$(dirname "$REPO")/peers}"
PEERS_VENV="${PEERS_VENV:-$PEERS_DIR/venv}"
PYTHON="${PYTHON:-python3}"
SLUGS_TREE=""
GR1C_TREE=""
CUDD_TREE=""
SKIP_OMEGA=0
while [ $# -gt 0 ]; do
    case "$1" in
        --slugs) SLUGS_TREE="${2:?--slugs needs a folder}"; shift 2 ;;
        --gr1c) GR1C_TREE="${2:?--gr1c needs a folder}"; shift 2 ;;
        --cudd) CUDD_TREE="${2:?--cudd needs a folder}"; shift 2 ;;
        --no-omega) SKIP_OMEGA=1; shift ;;
        -h|--help) usage; exit 0 ;;
        *) echo "install_peers.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done

refuse() { echo "install_peers.sh: $*" >&2; exit 2; }
for tree in "$SLUGS_TREE" "$GR1C_TREE" "$CUDD_TREE"; do
    [ -z "$tree" ] || [ -d "$tree" ] || refuse "no folder $tree"
done
case "$(cd "$(dirname "$PEERS_DIR")" 2>/dev/null && pwd)/$(basename "$PEERS_DIR")/" in
    "$REPO"/*) refuse "PEERS_DIR $PEERS_DIR is inside the repository; name a folder outside it" ;;
esac
if [ -z "$CUDD_TREE" ] && [ -n "$SLUGS_TREE" ]; then
    CUDD_TREE="$SLUGS_TREE/lib/cudd-3.0.0"
fi
if [ -n "$GR1C_TREE" ] && [ ! -x "${CUDD_TREE:-/nonexistent}/configure" ]; then
    refuse "gr1c needs CUDD 3.0.0's source tree: give --cudd CUDD_TREE or --slugs SLUGS_TREE"
fi
JOBS="$(nproc 2>/dev/null || echo 1)"
mkdir -p "$PEERS_DIR/bin" "$PEERS_DIR/build"

# A fresh copy of a source tree in PEERS_DIR/build/NAME.
fresh_copy() {
    rm -rf "$PEERS_DIR/build/$2"
    mkdir -p "$PEERS_DIR/build/$2"
    cp -a "$1/." "$PEERS_DIR/build/$2/"
}

if [ -n "$SLUGS_TREE" ]; then
    echo "building slugs from $SLUGS_TREE"
    fresh_copy "$SLUGS_TREE" slugs
    # -mtune=native only tunes; the code runs on any x86-64, as gr1c's does.
    make -C "$PEERS_DIR/build/slugs/src" -j "$JOBS" >"$PEERS_DIR/build/slugs.log" 2>&1 \
        || refuse "slugs did not build; see $PEERS_DIR/build/slugs.log"
    cp "$PEERS_DIR/build/slugs/src/slugs" "$PEERS_DIR/bin/slugs"
fi

if [ -n "$GR1C_TREE" ]; then
    echo "building gr1c from $GR1C_TREE with CUDD from $CUDD_TREE"
    fresh_copy "$GR1C_TREE" gr1c
    mkdir -p "$PEERS_DIR/build/gr1c/extern/src"
    cp -a "$CUDD_TREE/." "$PEERS_DIR/build/gr1c/extern/src/cudd-3.0.0/"
    # A git checkout stamps each file with the time it was written, so CUDD's
    # configure.ac can look newer than the aclocal.m4 and configure made from
    # it, and make would run automake 1.14 (not on most machines) to remake
    # them: one timestamp for every file of the copy leaves them as shipped.
    stamp="$(date +%s)"
    find "$PEERS_DIR/build/gr1c/extern/src/cudd-3.0.0" -exec touch -h -d "@$stamp" {} +
    (cd "$PEERS_DIR/build/gr1c" && sh ./build-deps.sh \
        && make -j "$JOBS" RELEASE=1 gr1c) >"$PEERS_DIR/build/gr1c.log" 2>&1 \
        || refuse "gr1c did not build; see $PEERS_DIR/build/gr1c.log"
    cp "$PEERS_DIR/build/gr1c/gr1c" "$PEERS_DIR/bin/gr1c"
fi

if [ "$SKIP_OMEGA" = 0 ]; then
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
fi

for tool in slugs gr1c; do
    if [ -x "$PEERS_DIR/bin/$tool" ]; then
        echo "$tool: $PEERS_DIR/bin/$tool"
    elif command -v "$tool" >/dev/null 2>&1; then
        echo "$tool: $(command -v "$tool") (on PATH)"
    else
        echo "$tool: not built (give --$tool TREE); compare_peers.py skips it"
    fi
done
