#!/usr/bin/env python
"""Run ``gr1kit check --json`` over the benchmark families; write CSV and a plot.

Each instance runs in a fresh process with a wall-clock limit.  For each file
the CSV row records the family, the parameter N (from the file name), the
verdict and the expected verdict, the wall time, the seconds of every phase
(synthesis and verification side by side), the child's peak memory, the size
of the explicit strategy, whether z3 verified it, and a status:

``ok``                   finished, verdict as expected (or expectation unknown)
``timeout``              killed or over ``--timeout``
``error``                any other failure (bad input, out of memory, crash)
``WRONG VERDICT``        realizable where unrealizable was expected, or back
``VERIFICATION FAILED``  gr1kit's strategy failed its own z3 check (exit 4)
``skipped``              not run: a smaller N of the same series timed out
                         (``--keep-going`` runs it anyway)

Exit status: 1 if any row is WRONG VERDICT or VERIFICATION FAILED, else 0.
See ``benchmarks/README.md`` for the columns and examples.
"""
from __future__ import annotations

import argparse
import csv
import datetime as _dt
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _proc import last_json_line, run_child  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DEFAULT_BENCHMARKS = REPO / ".." / "shared" / "benchmarks"
DEFAULT_OUT = REPO / "benchmarks" / "results"

#: Known verdicts, as stated in the benchmark set's README
#: (``shared/benchmarks/README.md``, "Known verdicts"): every file is
#: realizable except these; keys are paths relative to the benchmark folder,
#: without the extension, so both formats of one example share an entry.
KNOWN_VERDICTS = {
    "slugs_examples/unrealizable1": "unrealizable",
    "slugs_examples/example_outermost_fixed_point_unrealizability": "unrealizable",
    "slugs_examples/basicEvasion": "unknown",
}
DEFAULT_VERDICT = "realizable"

#: ``--quick``: small instances of every family, about two minutes in all
#: with verification on a 2-core machine.  It also caps the explicit strategy
#: at QUICK_MAX_STATES (unless --max-states is given): past that gr1kit
#: verifies the symbolic certificate instead, which on AMBA is minutes faster
#: than enumerating and checking tens of thousands of explicit states.
QUICK = {
    "slugs_examples": None,  # all but basicEvasion (see QUICK_EXCLUDE)
    "genbuf": 4,
    "amba_synt15": 3,
    "amba_jcss12": 3,
    "grid_robot": 8,
}
QUICK_EXCLUDE = {"slugs_examples/basicEvasion"}
QUICK_MAX_STATES = 2000

PHASES = ("load", "encode", "fixpoint", "initial", "strategy", "explicit",
          "certificate", "verify")
SYNTHESIS = ("load", "encode", "fixpoint", "initial", "strategy", "explicit")
VERIFICATION = ("certificate", "verify")

# Per-phase columns are named after the phase, except that the z3 phase
# ("verify") is z3_check_s: verify_s is the sum of export and z3 check.
PHASE_COLUMNS = {p: ("z3_check_s" if p == "verify" else f"{p}_s") for p in PHASES}

COLUMNS = (["file", "family", "series", "param", "verdict", "expected", "status",
            "wall_s", "synthesis_s", "verify_s"]
           + [PHASE_COLUMNS[p] for p in PHASES]
           + ["peak_rss_mb", "bdd_nodes", "bdd_reorderings", "strategy_states",
              "explicit_complete", "verified", "phase_at_timeout", "note"])

BAD_STATUSES = ("WRONG VERDICT", "VERIFICATION FAILED")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--benchmarks", type=Path, default=DEFAULT_BENCHMARKS,
                   help="benchmark folder (default: ../shared/benchmarks from the repo)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help="where to write the CSV and the plot (default benchmarks/results)")
    p.add_argument("--tag", default=None,
                   help="file name stem of the outputs (default: run-DATE-TIME)")
    p.add_argument("--families", default=None,
                   help="comma-separated folders (e.g. genbuf,amba_synt15); default all")
    p.add_argument("--match", default=None, metavar="REGEX",
                   help="only files whose path relative to the folder matches REGEX")
    p.add_argument("--max-param", type=int, default=None,
                   help="skip instances whose parameter N exceeds this")
    p.add_argument("--ext", default="slugsin",
                   help="comma-separated file extensions to run (default: slugsin)")
    p.add_argument("--timeout", type=float, default=300.0,
                   help="seconds per instance (default 300)")
    p.add_argument("--no-verify", action="store_true", help="pass --no-verify to gr1kit")
    p.add_argument("--max-states", type=int, default=None,
                   help="pass --max-states N to gr1kit (default: gr1kit's own)")
    p.add_argument("--quick", action="store_true",
                   help="small instances of every family (about 2 minutes);"
                   f" implies --max-states {QUICK_MAX_STATES} unless given")
    p.add_argument("--expect", action="append", default=[], metavar="NAME=VERDICT",
                   help="override an expected verdict (realizable, unrealizable, unknown);"
                   " NAME is a file stem or a path relative to the folder; repeatable")
    p.add_argument("--probe-timeouts", action="store_true",
                   help="rerun each instance that timed out with a phase-reporting driver"
                   " to record which phase it was in (costs another timeout's worth)")
    p.add_argument("--keep-going", action="store_true",
                   help="after an instance times out, still run the larger N of its series"
                   " (default: record them as skipped)")
    p.add_argument("--no-plot", action="store_true", help="write the CSV only")
    p.add_argument("--gr1kit", default=None, metavar="CMD",
                   help="command that runs gr1kit (default: this Python -m gr1kit)")
    p.add_argument("--list", action="store_true", help="list the selected files and stop")
    return p.parse_args(argv)


def parse_name(rel: str):
    """Return (family, series, param) of a path like ``genbuf/genbuf_10.slugsin``."""
    folder, _, name = rel.rpartition("/")
    stem = name.rsplit(".", 1)[0]
    m = re.fullmatch(r"(.*?)_(\d+)", stem)
    if m:
        return folder or ".", m.group(1), int(m.group(2))
    return folder or ".", stem, None


def expected_verdicts(overrides):
    table = dict(KNOWN_VERDICTS)
    for item in overrides:
        name, sep, verdict = item.partition("=")
        if not sep or verdict not in ("realizable", "unrealizable", "unknown"):
            raise SystemExit(f"--expect {item!r}: want NAME=realizable|unrealizable|unknown")
        table[name] = verdict
    return table


def expected_for(key: str, table) -> str:
    stem = key.rsplit("/", 1)[-1]
    return table.get(key, table.get(stem, DEFAULT_VERDICT))


def select(args):
    root = args.benchmarks
    if not root.is_dir():
        raise SystemExit(f"no benchmark folder at {root}")
    exts = tuple("." + e.strip().lstrip(".") for e in args.ext.split(",") if e.strip())
    families = None
    if args.families:
        families = {f.strip() for f in args.families.split(",") if f.strip()}
        known = {p.name for p in root.iterdir() if p.is_dir()}
        unknown = families - known
        if unknown:
            raise SystemExit(f"unknown families {sorted(unknown)}; choose from {sorted(known)}")
    rows = []
    for path in sorted(root.rglob("*")):
        if not path.is_file() or not path.name.endswith(exts):
            continue
        rel = path.relative_to(root).as_posix()
        key = rel.rsplit(".", 1)[0]
        family, series, param = parse_name(rel)
        if families is not None and family not in families:
            continue
        if args.match and not re.search(args.match, rel):
            continue
        if args.max_param is not None and param is not None and param > args.max_param:
            continue
        if args.quick:
            if family not in QUICK or key in QUICK_EXCLUDE:
                continue
            cap = QUICK[family]
            if cap is not None and param is not None and param > cap:
                continue
        rows.append((path, rel, key, family, series, param))
    rows.sort(key=lambda r: (r[3], r[4], -1 if r[5] is None else r[5], r[1]))
    return rows


def gr1kit_command(args):
    if args.gr1kit:
        return args.gr1kit.split()
    return [sys.executable, "-m", "gr1kit"]


def _verdict(realizable):
    if realizable is None:
        return ""
    return "realizable" if realizable else "unrealizable"


def run_one(args, path, rel, key, family, series, param, expectations):
    cmd = gr1kit_command(args) + ["check", str(path), "--json", "--quiet",
                                  "--timeout", f"{args.timeout:g}"]
    if args.no_verify:
        cmd.append("--no-verify")
    if args.max_states is not None:
        cmd += ["--max-states", str(args.max_states)]
    # gr1kit's own --timeout stops the run, a long BDD operation included,
    # at most 5 s late (docs/solver.md); this kill is only a backstop.
    res = run_child(cmd, timeout=args.timeout + 30)
    row = dict.fromkeys(COLUMNS, "")
    row.update(file=rel, family=family, series=series,
               param="" if param is None else param,
               expected=expected_for(key, expectations),
               wall_s=f"{res.wall:.3f}", peak_rss_mb=f"{res.peak_rss_mb:.1f}")
    report = last_json_line(res.stdout) if res.returncode in (0, 1, 4) else None
    stderr = res.stderr.strip().splitlines()
    last_err = stderr[-1] if stderr else ""
    if res.killed or (res.returncode == 3 and "time budget" in last_err):
        row["status"] = "timeout"
        row["note"] = "killed" if res.killed else last_err
    elif report is None:
        row["status"] = "error"
        row["note"] = f"exit {res.returncode}: {last_err}"[:300]
    else:
        secs = report.get("seconds", {})
        for p in PHASES:
            if p in secs:
                row[PHASE_COLUMNS[p]] = f"{secs[p]:.4f}"
        row["synthesis_s"] = f"{sum(secs.get(p, 0.0) for p in SYNTHESIS):.4f}"
        if any(p in secs for p in VERIFICATION):
            row["verify_s"] = f"{sum(secs.get(p, 0.0) for p in VERIFICATION):.4f}"
        bdd = report.get("bdd") or {}
        row["bdd_nodes"] = bdd.get("nodes", "")
        row["bdd_reorderings"] = bdd.get("reorderings", "")
        row["verdict"] = _verdict(report.get("realizable"))
        for k in ("strategy_states", "explicit_complete", "verified"):
            v = report.get(k)
            row[k] = "" if v is None else v
        if report.get("explicit_stopped"):
            row["note"] = report["explicit_stopped"][:200]
        if row["expected"] != "unknown" and row["verdict"] != row["expected"]:
            row["status"] = "WRONG VERDICT"
        elif res.returncode == 4 or report.get("verified") is False:
            row["status"] = "VERIFICATION FAILED"
        else:
            row["status"] = "ok"
    if row["status"] == "timeout" and args.probe_timeouts:
        row["phase_at_timeout"] = probe_phase(args, path)
    return row


def probe_phase(args, path) -> str:
    """Rerun ``path`` with the phase-reporting driver; return the last phase."""
    driver = Path(__file__).resolve().parent / "_gr1kit_driver.py"
    until = "explicit" if args.no_verify else "verify"
    cmd = [sys.executable, str(driver), str(path), "--until", until]
    if args.max_states is not None:
        cmd += ["--max-states", str(args.max_states)]
    res = run_child(cmd, timeout=args.timeout)
    phases = [ln.split(None, 1)[1] for ln in res.stderr.splitlines()
              if ln.startswith("PHASE ")]
    if not res.killed:
        return f"(finished in the probe: {phases[-1] if phases else '?'})"
    return phases[-1] if phases else "?"


def write_plot(rows, png: Path, timeout: float):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    series = {}
    for r in rows:
        if r["param"] == "":
            continue
        series.setdefault(r["series"], []).append(r)
    if not series:
        return False
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for name, rs in sorted(series.items()):
        ok = [(int(r["param"]), float(r["wall_s"])) for r in rs if r["status"] == "ok"]
        late = [int(r["param"]) for r in rs if r["status"] == "timeout"]
        line = None
        if ok:
            ok.sort()
            (line,) = ax.plot([p for p, _ in ok], [t for _, t in ok], marker="o", label=name)
        if late:
            ax.scatter(late, [timeout] * len(late), marker="x", s=60,
                       color=line.get_color() if line else None,
                       label=None if line else f"{name} (timeout)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("family parameter N")
    ax.set_ylabel("wall time of gr1kit check [s]")
    ax.set_title("gr1kit check per instance (x: timeout)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return True


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.quick and args.max_states is None:
        args.max_states = QUICK_MAX_STATES
    expectations = expected_verdicts(args.expect)
    todo = select(args)
    if args.list:
        for r in todo:
            print(r[1])
        return 0
    if not todo:
        print("no benchmark files selected", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    tag = args.tag or _dt.datetime.now().strftime("run-%Y%m%d-%H%M%S")
    csv_path = args.out / f"{tag}.csv"
    png_path = args.out / f"{tag}.png"
    try:
        from tqdm import tqdm
    except ImportError:  # progress is a nicety, not a requirement
        tqdm = None
    bar = tqdm(total=len(todo), unit="file", file=sys.stderr, dynamic_ncols=True,
               disable=None) if tqdm else None
    say = bar.write if bar else (lambda s: print(s, file=sys.stderr, flush=True))
    rows = []
    given_up = set()  # series with a timeout at a smaller N
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        fh.flush()
        for path, rel, key, family, series, param in todo:
            if bar:
                bar.set_postfix_str(rel)
            if (family, series) in given_up and param is not None:
                row = dict.fromkeys(COLUMNS, "")
                row.update(file=rel, family=family, series=series, param=param,
                           expected=expected_for(key, expectations), status="skipped",
                           wall_s="0", note="a smaller N of this series timed out")
            else:
                row = run_one(args, path, rel, key, family, series, param, expectations)
            if row["status"] == "timeout" and not args.keep_going:
                given_up.add((family, series))
            rows.append(row)
            w.writerow(row)
            fh.flush()  # a partial run still leaves its rows
            say(f"{row['status']:>13}  {rel:55s} {float(row['wall_s']):8.2f}s"
                f"  {row['verdict'] or '-':12s} verify={row['verified']!s:5s}"
                f" {row['peak_rss_mb']:>7s} MiB"
                + (f"  [{row['phase_at_timeout']}]" if row["phase_at_timeout"] else ""))
            if bar:
                bar.update(1)
    if bar:
        bar.close()
    if not args.no_plot:
        try:
            if write_plot(rows, png_path, args.timeout):
                print(f"plot: {png_path}", file=sys.stderr)
        except ImportError:
            print("matplotlib not installed: no plot", file=sys.stderr)
    counts = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(f"csv: {csv_path}", file=sys.stderr)
    print("summary: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())),
          file=sys.stderr)
    bad = [r for r in rows if r["status"] in BAD_STATUSES]
    for r in bad:
        print(f"{r['status']}: {r['file']} (got {r['verdict'] or '-'},"
              f" expected {r['expected']})", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
