#!/usr/bin/env python
"""Time gr1kit against other GR(1) solvers on the same files; write CSV, plot, docs.

Tools (each run is a fresh process; runs alternate gr1kit, peer, gr1kit, peer
for every instance so that a slow spell of the machine hits both):

``gr1kit``  ``benchmarks/_gr1kit_driver.py`` in this Python: load, encode,
            fixpoint, initial check and (mode ``strategy``) the symbolic
            strategy -- the work omega's solver does (``--gr1kit-jobs N``:
            processes for the strategy relations; default gr1kit's own
            choice, which forks for large games, so on this 2-core machine
            gr1kit may use both cores where omega uses one).  ``gr1kit check`` also
            enumerates and verifies an explicit strategy, which the peers do
            not; ``--with-check`` adds ``check --no-verify`` runs as a third
            gr1kit column for reference.
``omega``   omega 0.4.0 in its own venv (``benchmarks/install_peers.sh``),
            through ``benchmarks/_omega_driver.py``; files whose liveness
            formulas have primes are "unsupported" by omega's solver.
``slugs``   if ``slugs`` is on PATH: ``slugs FILE`` (realizability) and
            ``slugs --symbolicStrategy FILE OUT`` (strategy); wall time only.
``gr1c``    reads only its own input language, not slugsin: listed as not
            applicable, never run.

Modes: ``realizability`` (winning set and initial check only) and
``strategy`` (plus the strategy).  Per instance, mode and tool: median of
``--repeats`` runs (default 3), min and max, peak memory, and the ratio
gr1kit / fastest peer of the medians.  Times are the tools' own phase
timings (parse/encode through strategy, no interpreter start-up); wall
times, with start-up, are in the CSV too.

Writes ``benchmarks/results/<tag>-runs.csv`` (every run),
``<tag>-summary.csv``, ``<tag>.png`` (log-log time vs parameter, one line per
tool and family) and, unless ``--no-docs``, refreshes ``docs/performance.md``.
"""
from __future__ import annotations

import argparse
import csv
import datetime as _dt
import os
import platform
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _proc import last_json_line, run_child  # noqa: E402
from run_benchmarks import (DEFAULT_BENCHMARKS, DEFAULT_OUT, REPO,  # noqa: E402
                            parse_name)

#: The peers' venv: ``$PEERS_VENV``, else ``peers/venv`` next to the repository
#: (where ``benchmarks/install_peers.sh`` puts it).
DEFAULT_PEER_PYTHON = (Path(os.environ["PEERS_VENV"]) if os.environ.get("PEERS_VENV")
                       else REPO.parent / "peers" / "venv") / "bin" / "python"
DEFAULT_FAMILIES = "genbuf,amba_synt15,amba_jcss12,grid_robot,slugs_examples"
MODES = ("realizability", "strategy")
DOC = REPO / "docs" / "performance.md"
#: The part of the docs page this script writes; the rest is hand-written.
BLOCK_BEGIN = ("<!-- compare_peers:begin (written by benchmarks/compare_peers.py;"
               " edit the script, not this section) -->")
BLOCK_END = "<!-- compare_peers:end -->"

#: ``--quick``: a few seconds' worth of each family.
QUICK_MAX = {"genbuf": 5, "amba_synt15": 5, "amba_jcss12": 4, "grid_robot": 16,
             "slugs_examples": None}
EXCLUDE = {"slugs_examples/basicEvasion"}  # unknown verdict, > 5 min for slugs

RUN_COLUMNS = ["file", "family", "series", "param", "mode", "tool", "rep", "status",
               "verdict", "time_s", "wall_s", "peak_rss_mb", "phases", "note"]
SUMMARY_COLUMNS = ["file", "family", "series", "param", "mode", "tool", "status",
                   "verdict", "runs", "median_s", "min_s", "max_s", "median_wall_s",
                   "peak_rss_mb", "ratio_vs_fastest_peer", "fastest_peer"]


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--benchmarks", type=Path, default=DEFAULT_BENCHMARKS)
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    p.add_argument("--tag", default=None, help="output file stem (default peers-DATE-TIME)")
    p.add_argument("--families", default=DEFAULT_FAMILIES)
    p.add_argument("--match", default=None, metavar="REGEX",
                   help="only files whose relative path matches REGEX")
    p.add_argument("--max-param", type=int, default=None)
    p.add_argument("--quick", action="store_true",
                   help=f"small instances only ({QUICK_MAX})")
    p.add_argument("--modes", default=",".join(MODES),
                   help="comma-separated: realizability,strategy (default both)")
    p.add_argument("--tools", default="gr1kit,omega,slugs",
                   help="comma-separated; a peer that is not installed is skipped")
    p.add_argument("--gr1kit-jobs", type=int, default=None, metavar="N",
                   help="processes gr1kit may use for the strategy relations"
                        " (default: its own choice)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per run")
    p.add_argument("--peer-python", type=Path, default=DEFAULT_PEER_PYTHON,
                   help="Python of the peers' venv (default $PEERS_VENV/bin/python,"
                   " else ../peers/venv/bin/python next to the repository)")
    p.add_argument("--with-check", action="store_true",
                   help="also time `gr1kit check --no-verify` (explicit enumeration"
                   " included) as tool gr1kit-check")
    p.add_argument("--keep-going", action="store_true",
                   help="after a tool times out on N, still try larger N of that family")
    p.add_argument("--from-runs", type=Path, nargs="+", default=None, metavar="RUNS.csv",
                   help="do not run anything: summarize the runs CSV(s) of earlier runs")
    p.add_argument("--command", action="append", default=[], metavar="TEXT",
                   help="with --from-runs: the command(s) that made those runs, for the"
                   " page's 'Reproduce' block (repeatable)")
    p.add_argument("--no-docs", action="store_true", help="do not touch docs/performance.md")
    p.add_argument("--docs", type=Path, default=DOC, help="where to write the docs page")
    return p.parse_args(argv)


# ---------------------------------------------------------------- tools

def _sum(secs, keys):
    return sum(float(secs.get(k, 0.0)) for k in keys)


class Tool:
    name = "?"
    peer = True

    def available(self):
        return True

    def command(self, path, mode, tmp):
        raise NotImplementedError

    def interpret(self, res, mode):
        """Return (status, verdict, time_s or None, phases dict, note)."""
        raise NotImplementedError


class Gr1kit(Tool):
    name = "gr1kit"
    peer = False
    jobs = None

    def command(self, path, mode, tmp):
        return ([sys.executable, str(HERE / "_gr1kit_driver.py"), str(path),
                 "--until", mode] + ([] if self.jobs is None else ["--jobs", str(self.jobs)]))

    def interpret(self, res, mode):
        d = last_json_line(res.stdout)
        if res.returncode != 0 or not d:
            return "error", "", None, {}, _tail(res.stderr)
        s = d["seconds"]
        keys = ["load", "encode", "fixpoint", "initial", "gather"]
        if mode == "strategy":
            keys.append("strategy")
        return "ok", _verdict(d["realizable"]), _sum(s, keys), s, ""


class Gr1kitCheck(Tool):
    name = "gr1kit-check"
    peer = False

    def command(self, path, mode, tmp):
        return [sys.executable, "-m", "gr1kit", "check", str(path), "--json", "--quiet",
                "--no-verify"]

    def interpret(self, res, mode):
        d = last_json_line(res.stdout)
        if res.returncode not in (0, 1) or not d:
            return "error", "", None, {}, _tail(res.stderr)
        s = d["seconds"]
        return "ok", _verdict(d["realizable"]), _sum(s, s.keys()), s, ""


class Omega(Tool):
    name = "omega"

    def __init__(self, python):
        self.python = Path(python)

    def available(self):
        if not self.python.exists():
            return False
        r = subprocess.run([str(self.python), "-c", "import omega.games.gr1"],
                           capture_output=True)
        return r.returncode == 0

    def version(self):
        r = subprocess.run([str(self.python), "-c",
                            "import importlib.metadata as m, dd;"
                            "print(m.version('omega'), m.version('dd'))"],
                           capture_output=True, text=True)
        return r.stdout.strip()

    def command(self, path, mode, tmp):
        cmd = [str(self.python), str(HERE / "_omega_driver.py"), str(path)]
        if mode == "realizability":
            cmd.append("--realizability-only")
        return cmd

    def interpret(self, res, mode):
        d = last_json_line(res.stdout)
        if not d:
            return "error", "", None, {}, _tail(res.stderr)
        if d.get("status") != "ok":
            return d.get("status", "error"), "", None, {}, d.get("reason", "")
        s = d["seconds"]
        keys = ["parse", "fixpoint", "initial"] + (["strategy"] if mode == "strategy" else [])
        return "ok", _verdict(d["realizable"]), _sum(s, keys), s, ""


class Slugs(Tool):
    name = "slugs"

    def available(self):
        return shutil.which("slugs") is not None

    def command(self, path, mode, tmp):
        if mode == "strategy":
            return ["slugs", "--symbolicStrategy", str(path), str(Path(tmp) / "strategy.bdd")]
        return ["slugs", str(path)]

    def interpret(self, res, mode):
        text = res.stdout + res.stderr
        if re.search(r"RESULT: Specification is unrealizable", text):
            return "ok", "unrealizable", None, {}, ""
        if re.search(r"RESULT: Specification is realizable", text):
            return "ok", "realizable", None, {}, ""
        return "error", "", None, {}, _tail(text)


def _verdict(b):
    return "realizable" if b else "unrealizable"


def _tail(text, n=200):
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return (lines[-1] if lines else "")[:n]


# ---------------------------------------------------------------- selection

def select(args):
    root = args.benchmarks
    fams = [f.strip() for f in args.families.split(",") if f.strip()]
    out = []
    for fam in fams:
        d = root / fam
        if not d.is_dir():
            raise SystemExit(f"no family folder {d}")
        for path in sorted(d.glob("*.slugsin")):
            rel = path.relative_to(root).as_posix()
            key = rel.rsplit(".", 1)[0]
            if key in EXCLUDE:
                continue
            family, series, param = parse_name(rel)
            if args.match and not re.search(args.match, rel):
                continue
            if args.max_param is not None and param is not None and param > args.max_param:
                continue
            if args.quick:
                cap = QUICK_MAX.get(family, 0)
                if param is not None and cap is not None and param > cap:
                    continue
            out.append((path, rel, family, series, param))
    out.sort(key=lambda r: (r[2], r[3], -1 if r[4] is None else r[4]))
    return out


# ---------------------------------------------------------------- run

def run_all(args, tools, todo, sink=None, runs=None):
    """Run every (instance, mode, repetition, tool); append rows to ``runs``.

    ``sink(row)`` is called after each run (the runs CSV is written as it
    goes).  Interrupted (Ctrl-C, SIGTERM), it stops and keeps what it has.
    """
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    bad = set(modes) - set(MODES)
    if bad:
        raise SystemExit(f"unknown modes {sorted(bad)}; choose from {MODES}")
    try:
        from tqdm import tqdm
    except ImportError:
        tqdm = None
    total = len(todo) * len(modes) * args.repeats * len(tools)
    bar = tqdm(total=total, unit="run", file=sys.stderr, dynamic_ncols=True,
               disable=None) if tqdm else None
    say = bar.write if bar else (lambda s: print(s, file=sys.stderr, flush=True))
    given_up = set()  # (tool, series, mode) that timed out or failed at a smaller N
    runs = [] if runs is None else runs
    emit = sink or (lambda row: None)
    try:
        _run_loop(args, tools, todo, modes, runs, emit, given_up, bar, say)
    except KeyboardInterrupt:
        say("interrupted: summarizing the runs so far")
    if bar:
        bar.close()
    return runs


def _run_loop(args, tools, todo, modes, runs, emit, given_up, bar, say):
    for path, rel, family, series, param in todo:
        for mode in modes:
            for rep in range(1, args.repeats + 1):
                for tool in tools:  # alternate tools within each repetition
                    if bar:
                        bar.set_postfix_str(f"{rel} {mode} {tool.name}")
                    row = dict(file=rel, family=family, series=series,
                               param="" if param is None else param, mode=mode,
                               tool=tool.name, rep=rep)
                    skip = (tool.name, series, mode) in given_up and param is not None
                    prev = [r for r in runs if r["file"] == rel and r["mode"] == mode
                            and r["tool"] == tool.name]
                    if prev and prev[-1]["status"] not in ("ok",):
                        # one timeout / unsupported is enough for this instance
                        row.update(status=prev[-1]["status"], note="not repeated")
                        runs.append(_fill(row))
                        emit(runs[-1])
                        if bar:
                            bar.update(1)
                        continue
                    if skip:
                        row.update(status="skipped", note="a smaller N timed out or failed")
                        runs.append(_fill(row))
                        emit(runs[-1])
                        if bar:
                            bar.update(1)
                        continue
                    with tempfile.TemporaryDirectory() as tmp:
                        res = run_child(tool.command(path, mode, tmp), timeout=args.timeout)
                    if res.killed:
                        status, verdict, t, phases, note = "timeout", "", None, {}, "killed"
                    else:
                        status, verdict, t, phases, note = tool.interpret(res, mode)
                    row.update(status=status, verdict=verdict,
                               time_s="" if t is None else f"{t:.4f}",
                               wall_s=f"{res.wall:.4f}",
                               peak_rss_mb=f"{res.peak_rss_mb:.1f}",
                               phases=" ".join(f"{k}={float(v):.3f}"
                                               for k, v in phases.items()),
                               note=note)
                    if status in ("timeout", "error") and not args.keep_going:
                        given_up.add((tool.name, series, mode))
                    runs.append(_fill(row))
                    emit(runs[-1])
                    shown = row["time_s"] or row["wall_s"]
                    say(f"{rel:45s} {mode:13s} {tool.name:12s} #{rep} {status:11s}"
                        f" {verdict:12s} {float(shown):9.3f}s {row['peak_rss_mb']:>7s} MiB"
                        + (f"  {note}" if note and status != "ok" else ""))
                    if bar:
                        bar.update(1)


def _fill(row):
    return {k: row.get(k, "") for k in RUN_COLUMNS}


def summarize(runs, tools):
    groups = {}
    for r in runs:
        groups.setdefault((r["file"], r["mode"], r["tool"]), []).append(r)
    rows = []
    for (file, mode, tool), rs in groups.items():
        ok = [r for r in rs if r["status"] == "ok"]
        first = rs[0]
        row = dict(file=file, family=first["family"], series=first["series"],
                   param=first["param"], mode=mode, tool=tool)
        verdicts = sorted({r["verdict"] for r in ok})
        if ok:
            times = [float(r["time_s"] or r["wall_s"]) for r in ok]
            walls = [float(r["wall_s"]) for r in ok]
            row.update(status="ok" if len(ok) == len(rs) else "partial",
                       verdict="/".join(verdicts), runs=len(ok),
                       median_s=f"{statistics.median(times):.4f}",
                       min_s=f"{min(times):.4f}", max_s=f"{max(times):.4f}",
                       median_wall_s=f"{statistics.median(walls):.4f}",
                       peak_rss_mb=f"{max(float(r['peak_rss_mb']) for r in ok):.1f}")
        else:
            row.update(status=first["status"], runs=0, verdict="")
        rows.append(row)
    # ratios, and verdict agreement
    by_inst = {}
    for row in rows:
        by_inst.setdefault((row["file"], row["mode"]), []).append(row)
    peer_names = {t.name for t in tools if t.peer}
    for (file, mode), rs in by_inst.items():
        peers = [r for r in rs if r["tool"] in peer_names and r.get("median_s")]
        fastest = min(peers, key=lambda r: float(r["median_s"])) if peers else None
        verdicts = {r["verdict"] for r in rs if r.get("verdict")}
        for r in rs:
            if len(verdicts) > 1:
                r["status"] = "DISAGREE"
            if r["tool"] not in peer_names and fastest is not None and r.get("median_s"):
                r["ratio_vs_fastest_peer"] = (
                    f"{float(r['median_s']) / max(float(fastest['median_s']), 1e-9):.3f}")
                r["fastest_peer"] = fastest["tool"]
    rows.sort(key=lambda r: (r["family"], r["series"],
                             -1 if r["param"] == "" else int(r["param"]), r["mode"], r["tool"]))
    return [{k: r.get(k, "") for k in SUMMARY_COLUMNS} for r in rows]


# ---------------------------------------------------------------- outputs

def write_csv(path, rows, columns):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)


def write_plot(summary, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    modes = sorted({r["mode"] for r in summary})
    fig, axes = plt.subplots(1, len(modes), figsize=(7 * len(modes), 5.5), squeeze=False)
    styles = {"gr1kit": "-", "omega": "--", "slugs": ":", "gr1kit-check": "-."}
    for ax, mode in zip(axes[0], modes):
        lines = {}
        for r in summary:
            if r["mode"] != mode or r["param"] == "" or not r["median_s"]:
                continue
            lines.setdefault((r["series"], r["tool"]), []).append(
                (int(r["param"]), float(r["median_s"]), float(r["min_s"]), float(r["max_s"])))
        colors = {}
        for (series, tool), pts in sorted(lines.items()):
            pts.sort()
            xs = [p[0] for p in pts]
            ys = [p[1] for p in pts]
            err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
            kw = {"color": colors[series]} if series in colors else {}
            line = ax.errorbar(xs, ys, yerr=err, linestyle=styles.get(tool, "-"), marker="o",
                               markersize=3, capsize=2, label=f"{series} / {tool}", **kw)
            colors.setdefault(series, line.lines[0].get_color())
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("family parameter N")
        ax.set_ylabel("median time [s] (bars: min-max)")
        ax.set_title(f"{mode}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="x-small")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def machine_info(omega_tool, with_load=True):
    info = {"nproc": os.cpu_count()}
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        with open("/proc/meminfo", encoding="utf-8") as fh:
            kb = int(fh.readline().split()[1])
        info["ram"] = f"{kb / 2**20:.1f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    info["os"] = platform.platform()
    info["python"] = platform.python_version()
    try:
        import importlib.metadata as md
        info["dd"] = md.version("dd")
        info["gr1kit"] = md.version("gr1kit")
    except Exception:
        pass
    try:
        from gr1kit.symbolic import make_manager
        info["cudd"] = _cudd_version(make_manager)
    except Exception as exc:  # the page says what it could not find
        info["cudd"] = f"unknown ({type(exc).__name__})"
    if with_load:  # measuring now: say which gr1kit tree was measured
        r = subprocess.run(["git", "-C", str(REPO), "describe", "--always", "--dirty"],
                           capture_output=True, text=True)
        if r.returncode == 0:
            info["gr1kit tree"] = r.stdout.strip() + " (git describe at the end of the run)"
    if omega_tool is not None and omega_tool.available():
        om, _, odd = omega_tool.version().partition(" ")
        info["omega"] = f"{om} (with dd {odd}, in a venv of its own)"  # no machine path
    try:
        if not with_load:
            raise OSError
        la = os.getloadavg()
        info["load"] = f"{la[0]:.2f} {la[1]:.2f} {la[2]:.2f} (1, 5, 15 min, at the end of the run)"
    except OSError:
        pass
    return info


def _cudd_version(make_manager):
    """CUDD's version as dd's compiled module states it (dd.cudd.__version__)."""
    import dd.cudd as cudd
    v = getattr(cudd, "__version__", None)
    if v:
        return str(v)
    src = Path(cudd.__file__).with_name("cudd.c")
    if src.exists():
        m = re.search(r"cudd-(\d+\.\d+\.\d+)", src.read_text(errors="replace"))
        if m:
            return m.group(1)
    return "unknown"


def _fmt(r):
    if not r or not r.get("median_s"):
        return r.get("status", "-") if r else "-"
    return f"{float(r['median_s']):.3g} [{float(r['min_s']):.3g}-{float(r['max_s']):.3g}]"


def markdown_table(summary, tools):
    names = [t.name for t in tools]
    idx = {(r["file"], r["mode"], r["tool"]): r for r in summary}
    keys = []
    for r in summary:
        k = (r["file"], r["mode"])
        if k not in keys:
            keys.append(k)
    head = (["instance", "N", "mode"] + [f"{n} s (median [min-max])" for n in names]
            + ["gr1kit / fastest peer"] + [f"{n} MiB" for n in names])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for file, mode in keys:
        rs = [idx.get((file, mode, n)) for n in names]
        any_row = next(r for r in rs if r)
        g = idx.get((file, mode, "gr1kit"))
        ratio = g.get("ratio_vs_fastest_peer") if g else ""
        if ratio:
            ratio = f"{float(ratio):.2f} (vs {g['fastest_peer']})"
        cells = ([Path(file).stem, str(any_row["param"]), mode] + [_fmt(r) for r in rs]
                 + [ratio or "-"]
                 + [(r.get("peak_rss_mb") or "-") if r else "-" for r in rs])
        if any(r and r["status"] == "DISAGREE" for r in rs):
            cells[0] += " **(verdicts disagree)**"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


PICTURE = "performance-peers.png"   # next to the docs page, shown on it


def _marked_block(text, path):
    """(start, end) of the section between the markers in ``text``, end
    past BLOCK_END; ValueError naming ``path`` when they are not there once
    each and in order."""
    begin = BLOCK_BEGIN.split(" (", 1)[0]
    starts, ends = text.count(begin), text.count(BLOCK_END)
    if starts != 1 or ends != 1 or text.index(begin) > text.index(BLOCK_END):
        raise ValueError(f"{path}: expected one '{begin} ...' line and one '{BLOCK_END}'"
                         f" line after it, found {starts} and {ends}; the script"
                         " rewrites only the section between them")
    return text.index(begin), text.index(BLOCK_END) + len(BLOCK_END)


def write_docs(path, summary, tools, info, command, skipped_tools, args, started,
               picture=None):
    """Write the measured section of the docs page ``path``.

    Only the section between ``BLOCK_BEGIN`` and ``BLOCK_END`` is
    replaced, so the hand-written rest of the page stays as it is.  A
    missing page is created with a title and the section.

    Raises
    ------
    ValueError
        If ``path`` exists without the markers (once each, in order):
        the page is left untouched rather than overwritten.
    """
    old = path.read_text(encoding="utf-8") if path.exists() else None
    span = _marked_block(old, path) if old is not None else None
    machine = "\n".join(f"- {k}: {v}" for k, v in info.items())
    gr = [r for r in summary if r["tool"] == "gr1kit" and r.get("ratio_vs_fastest_peer")]
    ratio_line = ""
    if gr:
        rs = sorted(float(r["ratio_vs_fastest_peer"]) for r in gr)
        ratio_line = (f"Over the {len(rs)} instance-mode pairs where both finished, "
                      f"gr1kit / fastest peer ranged from {rs[0]:.2f} to {rs[-1]:.2f} "
                      f"(median {statistics.median(rs):.2f}); below 1 means gr1kit was "
                      "faster.")
        med = {(r["file"], r["mode"], r["tool"]): float(r["median_s"])
               for r in summary if r.get("median_s")}
        big = sorted(float(r["ratio_vs_fastest_peer"]) for r in gr
                     if med.get((r["file"], r["mode"], r["fastest_peer"]), 0.0) >= 1.0)
        if big:
            ratio_line += (f"  Where the fastest peer needed at least 1 s ({len(big)} pairs; "
                           "below that, fixed costs of milliseconds and timing noise "
                           "dominate), the ratio ranged from "
                           f"{big[0]:.2f} to {big[-1]:.2f} (median {statistics.median(big):.2f}).")
        ratio_line += "\n"
    not_run = "".join(f"- {n}: {why}\n" for n, why in skipped_tools)
    picture_line = (f"\n![Median time against the family parameter N, log-log: a panel"
                    f" per mode, a colour per family, gr1kit solid, omega dashed]"
                    f"({picture.name})\n" if picture else "")
    jobs_line = ("gr1kit's fixpoint and strategy relations: "
                 + ("its default process count (in mode `realizability`, as"
                    " `gr1kit check --realizability-only` does, a second process forked"
                    " once the solve has run 0.25 s shares the goals, or, when the"
                    " encoding takes a second or more, solves the game from another"
                    " variable order, the first to finish giving the result; in mode"
                    " `strategy` that rival always races, and the relations of large"
                    " multi-goal games use up to one process per CPU (at most 4),"
                    f" here {min(os.cpu_count() or 1, 4)};"
                    " omega uses one; the memory column is this process's, or the"
                    " largest process's for the relations)" if args.gr1kit_jobs is None
                    else f"{args.gr1kit_jobs} process(es) (`--gr1kit-jobs`)") + ".")
    block = f"""{BLOCK_BEGIN}
### Measured: gr1kit and its peers

How to read the columns: `benchmarks/README.md`.

Run started {started}; {args.repeats} run(s) per tool, instance and mode,
alternating tools, each a fresh process; per-run limit {args.timeout:g} s.
Times are the tools' own phase timings in seconds (for gr1kit: load, encode,
fixpoint, initial check and, in mode `strategy`, the symbolic strategy; for
omega: slugsin parsing to BDDs, fixpoint, initial check, strategy), without
interpreter start-up; wall times with start-up are in the CSV.  Memory is the
peak RSS of the process (MiB), the largest over the runs.  Neither side
enumerates or verifies an explicit strategy here (that is `gr1kit check`;
see `benchmarks/run_benchmarks.py`).  {jobs_line}
{picture_line}
Reproduce (from the repository root, after `bash benchmarks/install_peers.sh`):

```
{command}
```

Machine:

{machine}

Tools not run:
{not_run or "- none"}

{ratio_line}
{markdown_table(summary, tools)}

Status words: `timeout` (over the limit), `unsupported` (omega: liveness with
primed variables, i.e. transition goals, which omega's GR(1) solver does not
take), `skipped` (a smaller instance of the same family timed out),
`error`.
{BLOCK_END}"""
    if span is None:
        text = f"# Performance: gr1kit and peer GR(1) solvers\n\n{block}\n"
    else:
        text = old[:span[0]] + block + old[span[1]:]
    path.write_text(text, encoding="utf-8")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    started = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    wanted = [t.strip() for t in args.tools.split(",") if t.strip()]
    omega = Omega(args.peer_python)
    gr1kit = Gr1kit()
    gr1kit.jobs = args.gr1kit_jobs
    catalog = {"gr1kit": gr1kit, "omega": omega, "slugs": Slugs()}
    tools, skipped = [], []
    for name in wanted:
        if name == "gr1c":
            skipped.append(("gr1c", "reads its own input language only, not slugsin"))
            continue
        if name not in catalog:
            raise SystemExit(f"unknown tool {name!r}; choose from {sorted(catalog)} or gr1c")
        t = catalog[name]
        if t.available():
            tools.append(t)
        else:
            where = (f"no omega at {args.peer_python} (run benchmarks/install_peers.sh)"
                     if name == "omega" else f"`{name}` not on PATH")
            skipped.append((name, where))
    if "gr1c" not in wanted:
        skipped.append(("gr1c", "reads its own input language only, not slugsin"
                        + ("; not on PATH either" if not shutil.which("gr1c") else "")))
    if args.with_check:
        tools.insert(1, Gr1kitCheck())
    for n, why in skipped:
        print(f"not running {n}: {why}", file=sys.stderr)
    if not any(t.peer for t in tools):
        print("warning: no peer available; timing gr1kit alone", file=sys.stderr)
    args.out.mkdir(parents=True, exist_ok=True)
    tag = args.tag or _dt.datetime.now().strftime("peers-%Y%m%d-%H%M%S")
    if args.from_runs:
        runs = []
        for f in args.from_runs:
            with open(f, newline="", encoding="utf-8") as fh:
                runs.extend(csv.DictReader(fh))
        mtime = max(_dt.datetime.fromtimestamp(f.stat().st_mtime) for f in args.from_runs)
        started = (f"before {mtime:%Y-%m-%d %H:%M} (summarized from "
                   + ", ".join(f"`{f.name}`" for f in args.from_runs) + ")")
        ran = {r["tool"] for r in runs}
        tools = [t for t in tools if t.name in ran]
        if "gr1kit-check" in ran and not any(t.name == "gr1kit-check" for t in tools):
            tools.insert(1, Gr1kitCheck())
        return _finish(args, argv, tools, skipped, runs, tag, started, omega)
    todo = select(args)
    if not todo:
        print("no benchmark files selected", file=sys.stderr)
        return 2
    import signal

    def on_term(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, on_term)
    with open(args.out / f"{tag}-runs.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=RUN_COLUMNS)
        w.writeheader()

        def sink(row):
            w.writerow(row)
            fh.flush()
        runs = run_all(args, tools, todo, sink)
    return _finish(args, argv, tools, skipped, runs, tag, started, omega)


def _finish(args, argv, tools, skipped, runs, tag, started, omega):
    summary = summarize(runs, tools)
    write_csv(args.out / f"{tag}-summary.csv", summary, SUMMARY_COLUMNS)
    try:
        write_plot(summary, args.out / f"{tag}.png")
    except ImportError:
        print("matplotlib not installed: no plot", file=sys.stderr)
    print(markdown_table(summary, tools))
    if not args.no_docs:
        shown = []
        skip_next = False
        for a in argv:  # the page gives the command that measures, not the re-summary
            if a == "--from-runs":
                skip_next = True  # nargs="+": drop the file names after it
                continue
            if skip_next and a.endswith(".csv"):
                continue
            skip_next = False
            if a.startswith("--from-runs="):
                continue
            shown.append(shlex.quote(a))
        command = ".venv/bin/python benchmarks/compare_peers.py " + " ".join(shown)
        if args.from_runs and args.command:
            command = "\n".join(args.command)
        info = machine_info(omega, with_load=not args.from_runs)
        try:  # a page the script may not write gets neither section nor picture
            if args.docs.exists():
                _marked_block(args.docs.read_text(encoding="utf-8"), args.docs)
        except ValueError as exc:
            print(exc, file=sys.stderr)
            return 2
        args.docs.parent.mkdir(parents=True, exist_ok=True)
        picture = args.docs.parent / PICTURE
        try:
            write_plot(summary, picture)
        except ImportError:
            picture = None
        write_docs(args.docs, summary, tools, info, command.strip(),
                   skipped, args, started, picture)
        print(f"docs: {args.docs}", file=sys.stderr)
    print(f"csv: {args.out / (tag + '-summary.csv')}", file=sys.stderr)
    return 1 if any(r["status"] == "DISAGREE" for r in summary) else 0


if __name__ == "__main__":
    raise SystemExit(main())
