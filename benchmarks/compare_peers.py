#!/usr/bin/env python
"""Time gr1kit against slugs, gr1c and omega on the same files; write CSV, plot, docs.

Every run is a whole process, timed from its start to its exit (interpreter
start-up, imports and writing the controller included), and the tools take
turns for every instance and repetition (gr1kit, gr1kit-lib, slugs, gr1c,
omega, gr1kit, ...) so that a slow spell of the machine hits them all.

Modes:

``realizability``  decide realizability only.
``controller``     decide, and write an explicit controller to a file.

Tools (the exact command lines are :func:`commands_text`):

``gr1kit``      ``gr1kit check FILE --no-verify`` with ``--realizability-only``
                or ``--strategy OUT.json``.
``gr1kit-lib``  the same pipeline in the process that calls it, as the
                explorer does (``benchmarks/_gr1kit_driver.py``): its time is
                the pipeline's own (load to the controller written), with the
                modules it uses imported before the clock starts.
``slugs``       ``slugs FILE`` and ``slugs --explicitStrategy --jsonOutput FILE
                OUT``.
``gr1c``        ``gr1c -r`` and ``gr1c -t json -o OUT`` on the file written in
                gr1c's language by :func:`gr1kit.formats.gr1c.dump_gr1c`
                (before the clock; ``-n`` as it says).
``omega``       omega 0.4.0 in its own venv through ``benchmarks/_omega_driver.py``
                (realizability only: omega writes no explicit controller; files
                whose liveness formulas have primes are "unsupported").

slugs and gr1c are found in ``PEERS_DIR/bin`` (``benchmarks/install_peers.sh``)
or on ``PATH``; a peer that is not there is skipped.  Per instance, mode and
tool: median of ``--repeats`` runs (default 3), min and max, peak memory, and
the ratios gr1kit / fastest peer and gr1kit-lib / fastest peer of the medians.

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
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _peers import PEERS_DIR, peer_binary  # noqa: E402
from _proc import last_json_line, run_child  # noqa: E402
from run_benchmarks import (DEFAULT_BENCHMARKS, DEFAULT_OUT, REPO,  # noqa: E402
                            parse_name)

#: The peers' venv: ``$PEERS_VENV``, else ``PEERS_DIR/venv`` (where
#: ``benchmarks/install_peers.sh`` puts it).
DEFAULT_PEER_PYTHON = (Path(os.environ["PEERS_VENV"]) if os.environ.get("PEERS_VENV")
                       else PEERS_DIR / "venv") / "bin" / "python"
DEFAULT_FAMILIES = "genbuf,amba_synt15,amba_jcss12,grid_robot,slugs_examples"
MODES = ("realizability", "controller")
DEFAULT_TOOLS = "gr1kit,gr1kit-lib,slugs,gr1c,omega"
DOC = REPO / "docs" / "performance.md"
#: The part of the docs page this script writes; the rest is hand-written.
BLOCK_BEGIN = ("<!-- compare_peers:begin (written by benchmarks/compare_peers.py;"
               " edit the script, not this section) -->")
BLOCK_END = "<!-- compare_peers:end -->"

#: ``--quick``: a few seconds' worth of each family.
QUICK_MAX = {"genbuf": 5, "amba_synt15": 5, "amba_jcss12": 4, "grid_robot": 16,
             "slugs_examples": None}
EXCLUDE = {"slugs_examples/basicEvasion"}  # unknown verdict, > 5 min for slugs

#: The issue's targets: the fastest peer's whole-process median (s) above
#: which gr1kit's whole process must be within a ratio of it, and below which
#: gr1kit's whole process must be within an absolute time and its pipeline
#: in-process within a ratio of the peer's whole process.
TARGET_SLOW_PEER_S, TARGET_SLOW_RATIO = 1.0, 0.5
TARGET_PEER_S, TARGET_RATIO = 0.3, 1.0
TARGET_FAST_WHOLE_S, TARGET_FAST_LIB_RATIO = 0.15, 2.0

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
                   help="comma-separated: realizability,controller (default both)")
    p.add_argument("--tools", default=DEFAULT_TOOLS,
                   help="comma-separated; a peer that is not installed is skipped")
    p.add_argument("--gr1kit-jobs", type=int, default=None, metavar="N",
                   help="gr1kit's --jobs (default: its own choice)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per run")
    p.add_argument("--peer-python", type=Path, default=DEFAULT_PEER_PYTHON,
                   help="Python of the peers' venv (default $PEERS_VENV/bin/python,"
                   " else PEERS_DIR/venv/bin/python, PEERS_DIR defaulting to peers/"
                   " next to the repository)")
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
    """One program measured: how to run it on a file in a mode, and read it."""

    name = "?"
    peer = True
    modes = MODES

    def available(self):
        return True

    def why_not(self):
        return "not installed"

    def version(self):
        return ""

    def prepare(self, path, workdir):
        """Make what the tool reads from ``path`` before any clock runs."""

    def command(self, path, mode, tmp):
        raise NotImplementedError

    def template(self, mode):
        """The command line, with FILE and OUT for the file names."""
        return " ".join(shlex.quote(c) for c in self.command(Path("FILE"), mode, "TMP")
                        ).replace("TMP/", "")

    def interpret(self, res, mode, tmp):
        """Return (status, verdict, time_s or None, phases dict, note)."""
        raise NotImplementedError


class Gr1kit(Tool):
    name = "gr1kit"
    peer = False
    jobs = None

    def command(self, path, mode, tmp):
        cmd = [sys.executable, "-m", "gr1kit", "check", str(path), "--no-verify",
               "--json", "--quiet"]
        cmd += (["--realizability-only"] if mode == "realizability"
                else ["--strategy", str(Path(tmp) / "OUT.json")])
        return cmd + ([] if self.jobs is None else ["--jobs", str(self.jobs)])

    def template(self, mode):
        return super().template(mode).replace(sys.executable, ".venv/bin/python")

    def interpret(self, res, mode, tmp):
        d = last_json_line(res.stdout)
        if res.returncode not in (0, 1) or not d or "realizable" not in d:
            return "error", "", None, {}, _tail(res.stderr)
        if mode == "controller" and d["realizable"] and not d.get("explicit_complete"):
            return "too-large", "", None, d["seconds"], d.get("explicit_stopped", "")
        return "ok", _verdict(d["realizable"]), res.wall, d["seconds"], ""


class Gr1kitLib(Tool):
    name = "gr1kit-lib"
    peer = False
    jobs = None

    def command(self, path, mode, tmp):
        cmd = [sys.executable, str(HERE / "_gr1kit_driver.py"), str(path)]
        cmd += (["--until", "realizability"] if mode == "realizability"
                else ["--until", "explicit", "--strategy", str(Path(tmp) / "OUT.json")])
        return cmd + ([] if self.jobs is None else ["--jobs", str(self.jobs)])

    def template(self, mode):
        return super().template(mode).replace(sys.executable + " " + str(HERE) + "/",
                                              ".venv/bin/python benchmarks/")

    def interpret(self, res, mode, tmp):
        d = last_json_line(res.stdout)
        if res.returncode != 0 or not d:
            return "error", "", None, {}, _tail(res.stderr)
        s = d["seconds"]
        if mode == "controller" and d["realizable"] and not d.get("explicit_complete"):
            return "too-large", "", None, s, ""
        return "ok", _verdict(d["realizable"]), _sum(s, s.keys()), s, ""


class Omega(Tool):
    name = "omega"
    modes = ("realizability",)

    def __init__(self, python):
        self.python = Path(python)

    def available(self):
        if not self.python.exists():
            return False
        r = subprocess.run([str(self.python), "-c", "import omega.games.gr1"],
                           capture_output=True)
        return r.returncode == 0

    def why_not(self):
        return f"no omega at {self.python} (run benchmarks/install_peers.sh)"

    def version(self):
        r = subprocess.run([str(self.python), "-c",
                            "import importlib.metadata as m;"
                            "print(m.version('omega'), m.version('dd'))"],
                           capture_output=True, text=True)
        om, _, odd = r.stdout.strip().partition(" ")
        return f"{om} (with dd {odd}, in a venv of its own)"

    def command(self, path, mode, tmp):
        return [str(self.python), str(HERE / "_omega_driver.py"), str(path),
                "--realizability-only"]

    def template(self, mode):
        return "PEERS_DIR/venv/bin/python benchmarks/_omega_driver.py FILE --realizability-only"

    def interpret(self, res, mode, tmp):
        d = last_json_line(res.stdout)
        if not d:
            return "error", "", None, {}, _tail(res.stderr)
        if d.get("status") != "ok":
            return d.get("status", "error"), "", None, {}, d.get("reason", "")
        return "ok", _verdict(d["realizable"]), res.wall, d["seconds"], ""


class Slugs(Tool):
    name = "slugs"

    def available(self):
        return peer_binary("slugs") is not None

    def why_not(self):
        return "no `slugs` in PEERS_DIR/bin or on PATH (benchmarks/install_peers.sh --slugs)"

    def command(self, path, mode, tmp):
        exe = peer_binary("slugs") or "slugs"
        if mode == "controller":
            return [exe, "--explicitStrategy", "--jsonOutput", str(path),
                    str(Path(tmp) / "OUT.json")]
        return [exe, str(path)]

    def template(self, mode):
        return super().template(mode).replace(peer_binary("slugs") or "slugs", "slugs")

    def interpret(self, res, mode, tmp):
        text = res.stdout + res.stderr
        if re.search(r"RESULT: Specification is unrealizable", text):
            return "ok", "unrealizable", res.wall, {}, ""
        if re.search(r"RESULT: Specification is realizable", text):
            if mode == "controller" and not _written(tmp):
                return "error", "", None, {}, "no controller written"
            return "ok", "realizable", res.wall, {}, ""
        return "error", "", None, {}, _tail(text)


class Gr1c(Tool):
    name = "gr1c"

    def __init__(self):
        self.translated = {}

    def available(self):
        return peer_binary("gr1c") is not None

    def why_not(self):
        return "no `gr1c` in PEERS_DIR/bin or on PATH (benchmarks/install_peers.sh --gr1c)"

    def version(self):
        r = subprocess.run([peer_binary("gr1c"), "-V"], capture_output=True, text=True)
        return (r.stdout.strip().splitlines() or ["?"])[0]

    def prepare(self, path, workdir):
        if path in self.translated:
            return
        from gr1kit.formats.gr1c import dump_gr1c
        from gr1kit.tasks import load_spec
        out = dump_gr1c(load_spec(str(path)))
        spc = Path(workdir) / (f"{len(self.translated)}-" + Path(path).stem + ".spc")
        spc.write_text(out.text, encoding="utf-8")
        self.translated[path] = (spc, out.init)

    def command(self, path, mode, tmp):
        spc, init = self.translated.get(path, (Path("FILE.spc"), "INIT"))
        exe = peer_binary("gr1c") or "gr1c"
        if mode == "controller":
            return [exe, "-n", init, "-t", "json", "-o", str(Path(tmp) / "OUT.json"), str(spc)]
        return [exe, "-r", "-n", init, str(spc)]

    def template(self, mode):
        return super().template(mode).replace(peer_binary("gr1c") or "gr1c", "gr1c")

    def interpret(self, res, mode, tmp):
        if res.returncode == 3:
            return "ok", "unrealizable", res.wall, {}, ""
        if res.returncode == 0:
            if mode == "controller" and not _written(tmp):
                return "error", "", None, {}, "no controller written"
            return "ok", "realizable", res.wall, {}, ""
        return "error", "", None, {}, _tail(res.stdout + res.stderr)


def _written(tmp):
    out = Path(tmp) / "OUT.json"
    return out.exists() and out.stat().st_size > 0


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
    runs = [] if runs is None else runs
    emit = sink or (lambda row: None)
    try:
        with tempfile.TemporaryDirectory() as workdir:
            _run_loop(args, tools, todo, modes, runs, emit, bar, say, workdir)
    except KeyboardInterrupt:
        say("interrupted: summarizing the runs so far")
    if bar:
        bar.close()
    return runs


def _run_loop(args, tools, todo, modes, runs, emit, bar, say, workdir):
    given_up = set()  # (tool, series, mode) that timed out or failed at a smaller N
    last = {}         # (file, mode, tool) -> status of its last run
    for path, rel, family, series, param in todo:
        for tool in tools:
            tool.prepare(path, workdir)
        for mode in modes:
            for rep in range(1, args.repeats + 1):
                for tool in tools:  # alternate tools within each repetition
                    if bar:
                        bar.update(1)
                        bar.set_postfix_str(f"{rel} {mode} {tool.name}")
                    if mode not in tool.modes:
                        continue
                    row = dict(file=rel, family=family, series=series,
                               param="" if param is None else param, mode=mode,
                               tool=tool.name, rep=rep)
                    key = (rel, mode, tool.name)
                    if last.get(key, "ok") != "ok":
                        # one timeout / unsupported is enough for this instance
                        row.update(status=last[key], note="not repeated")
                    elif (tool.name, series, mode) in given_up and param is not None:
                        row.update(status="skipped", note="a smaller N timed out or failed")
                    else:
                        row.update(_measure(args, tool, path, mode))
                        if row["status"] in ("timeout", "error") and not args.keep_going:
                            given_up.add((tool.name, series, mode))
                        shown = row["time_s"] or row["wall_s"]
                        say(f"{rel:45s} {mode:13s} {tool.name:10s} #{rep} {row['status']:11s}"
                            f" {row['verdict']:12s} {float(shown):9.3f}s"
                            f" {row['peak_rss_mb']:>7s} MiB"
                            + (f"  {row['note']}" if row["note"] and row["status"] != "ok"
                               else ""))
                    last[key] = row["status"]
                    runs.append(_fill(row))
                    emit(runs[-1])


def _measure(args, tool, path, mode) -> dict:
    """One run of ``tool``: the columns of its row that it decides."""
    with tempfile.TemporaryDirectory() as tmp:
        res = run_child(tool.command(path, mode, tmp), timeout=args.timeout)
        if res.killed:
            status, verdict, t, phases, note = "timeout", "", None, {}, "killed"
        else:
            status, verdict, t, phases, note = tool.interpret(res, mode, tmp)
    return dict(status=status, verdict=verdict, time_s="" if t is None else f"{t:.4f}",
                wall_s=f"{res.wall:.4f}", peak_rss_mb=f"{res.peak_rss_mb:.1f}",
                phases=" ".join(f"{k}={float(v):.3f}" for k, v in phases.items()),
                note=note)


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
    order = {t.name: i for i, t in enumerate(tools)}
    rows.sort(key=lambda r: (r["family"], r["series"],
                             -1 if r["param"] == "" else int(r["param"]),
                             MODES.index(r["mode"]) if r["mode"] in MODES else len(MODES),
                             order.get(r["tool"], len(order)), r["tool"]))
    return [{k: r.get(k, "") for k in SUMMARY_COLUMNS} for r in rows]


def target(whole, lib, peer_s):
    """Whether the issue's target holds for one instance and mode.

    ``whole`` and ``lib`` are gr1kit's and gr1kit-lib's medians (None when
    not measured), ``peer_s`` the fastest peer's.  Returns ``(met, rule)``,
    ``met`` None when a time the rule needs is missing.
    """
    if peer_s >= TARGET_SLOW_PEER_S:
        rule = f"<= {TARGET_SLOW_RATIO:g}x"
        return (None if whole is None else whole <= TARGET_SLOW_RATIO * peer_s), rule
    if peer_s >= TARGET_PEER_S:
        rule = f"<= {TARGET_RATIO:g}x"
        return (None if whole is None else whole <= TARGET_RATIO * peer_s), rule
    rule = f"<= {TARGET_FAST_WHOLE_S:g} s, lib <= {TARGET_FAST_LIB_RATIO:g}x"
    if whole is None or lib is None:
        return None, rule
    return whole <= TARGET_FAST_WHOLE_S and lib <= TARGET_FAST_LIB_RATIO * peer_s, rule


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
    modes = [m for m in MODES if any(r["mode"] == m for r in summary)]
    fig, axes = plt.subplots(1, len(modes), figsize=(7 * len(modes), 5.5), squeeze=False)
    styles = {"gr1kit": "-", "gr1kit-lib": (0, (1, 1)), "slugs": ":", "gr1c": "-.",
              "omega": "--"}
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
        ax.set_ylabel("median seconds (bars: min-max)")
        ax.set_title(f"{mode}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="xx-small", ncol=2)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def machine_info(tools, with_load=True):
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
        info["cudd"] = _cudd_version()
    except Exception as exc:  # the page says what it could not find
        info["cudd"] = f"unknown ({type(exc).__name__})"
    if with_load:  # measuring now: say which gr1kit tree was measured
        r = subprocess.run(["git", "-C", str(REPO), "describe", "--always", "--dirty"],
                           capture_output=True, text=True)
        if r.returncode == 0:
            info["gr1kit tree"] = r.stdout.strip() + " (git describe at the end of the run)"
        info["gr1kit bytecode"] = "written before the runs (`compileall`), as a wheel's install does"
    for t in tools:
        if t.peer and t.available():
            v = t.version()
            if v:
                info[t.name] = v
    try:
        if not with_load:
            raise OSError
        la = os.getloadavg()
        info["load"] = f"{la[0]:.2f} {la[1]:.2f} {la[2]:.2f} (1, 5, 15 min, at the end of the run)"
    except OSError:
        pass
    return info


def _cudd_version():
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


def _num(x):
    return f"{x:.3g}" if x >= 0.001 else f"{x:.1g}"


def _cell(r):
    if not r:
        return "-"
    if not r.get("median_s"):
        return r.get("status", "-")
    return _num(float(r["median_s"]))


def markdown_table(summary, tools):
    """One row per instance and mode: every tool's median and the ratios."""
    names = [t.name for t in tools]
    peers = [t.name for t in tools if t.peer]
    idx = {(r["file"], r["mode"], r["tool"]): r for r in summary}
    keys = []
    for r in summary:
        k = (r["file"], r["mode"])
        if k not in keys:
            keys.append(k)
    head = (["instance", "mode"] + [f"{n} s" for n in names]
            + ["fastest peer", "gr1kit / fastest", "gr1kit-lib / fastest", "target"])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for file, mode in keys:
        rs = [idx.get((file, mode, n)) for n in names]
        timed = [idx[(file, mode, p)] for p in peers
                 if (file, mode, p) in idx and idx[(file, mode, p)].get("median_s")]
        fastest = min(timed, key=lambda r: float(r["median_s"])) if timed else None

        def ratio(tool):
            g = idx.get((file, mode, tool))
            return f"{float(g['ratio_vs_fastest_peer']):.2f}" if g and g.get(
                "ratio_vs_fastest_peer") else "-"

        goal = "-"
        if fastest is not None:
            med = {n: float(idx[(file, mode, n)]["median_s"]) for n in ("gr1kit", "gr1kit-lib")
                   if idx.get((file, mode, n), {}).get("median_s")}
            met, rule = target(med.get("gr1kit"), med.get("gr1kit-lib"),
                               float(fastest["median_s"]))
            goal = ("met" if met else "missed" if met is False else "-") + f" ({rule})"
        cells = ([Path(file).stem, mode] + [_cell(r) for r in rs]
                 + [fastest["tool"] if fastest else "-", ratio("gr1kit"), ratio("gr1kit-lib"),
                    goal])
        if any(r and r["status"] == "DISAGREE" for r in rs):
            cells[0] += " **(verdicts disagree)**"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def target_counts(summary, tools):
    """``{mode: (met, missed)}`` over the rows of :func:`markdown_table`."""
    out = {}
    for line in markdown_table(summary, tools).splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        met, missed = out.get(cells[1], (0, 0))
        out[cells[1]] = (met + cells[-1].startswith("met"),
                         missed + cells[-1].startswith("missed"))
    return out


def commands_text(tools):
    """The command line of every tool in every mode, for the page."""
    lines = []
    for t in tools:
        for mode in MODES:
            if mode in t.modes:
                lines.append(f"- {t.name}, {mode}: `{t.template(mode)}`")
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
    counts = target_counts(summary, tools)
    target_line = "".join(
        f"- {mode}: target met on {met} of {met + missed} instances measured\n"
        for mode, (met, missed) in counts.items() if met + missed)
    not_run = "".join(f"- {n}: {why}\n" for n, why in skipped_tools)
    picture_line = (f"\n![Median seconds against the family parameter N, log-log: a panel"
                    f" per mode, a colour per family, a line style per tool]"
                    f"({picture.name})\n" if picture else "")
    jobs = ("its default process count" if args.gr1kit_jobs is None
            else f"`--jobs {args.gr1kit_jobs}`")
    block = f"""{BLOCK_BEGIN}
### Measured: gr1kit and its peers

Run started {started}; {args.repeats} run(s) per tool, instance and mode, the
tools taking turns, each run a fresh process; per-run limit {args.timeout:g} s.
Seconds are medians of whole processes, start to exit, except `gr1kit-lib`:
the same pipeline timed inside its process (`benchmarks/_gr1kit_driver.py`,
its modules imported before the clock), as the explorer calls it.  gr1kit
ran with {jobs}.  The ratios divide gr1kit's medians by the fastest peer's;
below 1 gr1kit was faster.  Min, max and peak memory of every run are in the
CSV (`benchmarks/README.md` has its columns).  `target`: the issue's rule
for the fastest peer's time (at least {TARGET_SLOW_PEER_S:g} s: gr1kit within
{TARGET_SLOW_RATIO:g}x; {TARGET_PEER_S:g}-{TARGET_SLOW_PEER_S:g} s: within
{TARGET_RATIO:g}x; below: gr1kit's whole process within
{TARGET_FAST_WHOLE_S:g} s and gr1kit-lib within {TARGET_FAST_LIB_RATIO:g}x).
{picture_line}
Reproduce (from the repository root, after `bash benchmarks/install_peers.sh
--slugs SLUGS_TREE --gr1c GR1C_TREE`):

```
{command}
```

Each tool's command (FILE the benchmark file, FILE.spc its translation by
`benchmarks/gr1c_translation.py`, INIT the `-n` it prints, OUT the controller):

{commands_text(tools)}

Machine:

{machine}

Tools not run:
{not_run or "- none"}

{target_line}
{markdown_table(summary, tools)}

Status words: `timeout` (over the limit), `unsupported` (omega: liveness with
primed variables, which omega's GR(1) solver does not take), `too-large`
(the explicit controller exceeds gr1kit's `--max-states`), `skipped` (a
smaller instance of the same family timed out or failed), `error`; `-` not
run in that mode.
{BLOCK_END}"""
    if span is None:
        text = f"# Performance: gr1kit and peer GR(1) solvers\n\n{block}\n"
    else:
        text = old[:span[0]] + block + old[span[1]:]
    path.write_text(text, encoding="utf-8")


def make_tools(args):
    """The tools asked for that can run, and (name, why) for those that cannot."""
    gr1kit, lib = Gr1kit(), Gr1kitLib()
    gr1kit.jobs = lib.jobs = args.gr1kit_jobs
    catalog = {"gr1kit": gr1kit, "gr1kit-lib": lib, "slugs": Slugs(), "gr1c": Gr1c(),
               "omega": Omega(args.peer_python)}
    tools, skipped = [], []
    for name in [t.strip() for t in args.tools.split(",") if t.strip()]:
        if name not in catalog:
            raise SystemExit(f"unknown tool {name!r}; choose from {', '.join(catalog)}")
        t = catalog[name]
        if t.available():
            tools.append(t)
        else:
            skipped.append((name, t.why_not()))
    return tools, skipped


def compile_gr1kit(package=None):
    """Write the bytecode of gr1kit's modules (or of the folder ``package``),
    as installing a wheel does.

    An editable install leaves it to the first import, and none is written
    where ``PYTHONDONTWRITEBYTECODE`` is set: each process would then
    compile every module it imports (about 35 ms of a small game's 0.11 s).
    Returns whether every module compiled.
    """
    import compileall
    if package is None:
        import gr1kit
        package = Path(gr1kit.__file__).parent
    return bool(compileall.compile_dir(str(package), quiet=1))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    started = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    tools, skipped = make_tools(args)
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
        return _finish(args, argv, tools, skipped, runs, tag, started)
    todo = select(args)
    if not todo:
        print("no benchmark files selected", file=sys.stderr)
        return 2
    compile_gr1kit()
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
    return _finish(args, argv, tools, skipped, runs, tag, started)


def _finish(args, argv, tools, skipped, runs, tag, started):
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
        drop_one = False
        for a in argv:  # the page gives the command that measures, not the re-summary
            if drop_one:       # the value of --out, --tag or --docs: where, not what
                drop_one = False
                continue
            if a in ("--out", "--tag", "--docs"):
                drop_one = True
                continue
            if a == "--from-runs":
                skip_next = True  # nargs="+": drop the file names after it
                continue
            if skip_next and a.endswith(".csv"):
                continue
            skip_next = False
            if a.startswith(("--from-runs=", "--out=", "--tag=", "--docs=")):
                continue
            shown.append(shlex.quote(a))
        command = ".venv/bin/python benchmarks/compare_peers.py " + " ".join(shown)
        if args.from_runs and args.command:
            command = "\n".join(args.command)
        info = machine_info(tools, with_load=not args.from_runs)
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
