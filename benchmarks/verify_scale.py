#!/usr/bin/env python3
"""Make and verify the certificates of the largest benchmark instances, over several sittings.

The z3 check of a large certificate takes hours (genbuf_100: about 16 h
of two cores), more than one sitting.  This runner keeps, per instance,
the certificate and the journal of its verification (`gr1kit verify
--journal`, docs/formats/journal.md) in a directory you name (`--out DIR`;
by default `gr1kit-verify-scale` in the system's temporary directory, never
inside the repository), so that each invocation goes on where the last
one stopped:

1. no certificate yet: `gr1kit check FILE --no-verify --certificate CERT`
   (synthesis and the certificate's export; written to a temporary name
   and renamed when complete, so an interrupted export leaves none);
2. then `gr1kit verify FILE CERT --journal JOURNAL --timeout BUDGET`: the
   goals verified are recorded in the journal as they finish; over the
   budget the run stops (exit 3) and the next invocation goes on.

Each step appends a row to `DIR/log.csv` (UTC time, instance, step, exit
code, wall seconds, peak RSS of gr1kit's main process, goals recorded /
goals), and the last line printed per instance says where it stands:
`verified` (exit 0 of a verify whose goals are all in the journal),
`FAILED` (exit 4), or `N/M goals`.  The summed wall seconds of the goals
in the journal are the verification's cost, whatever the number of
sittings.  `--status` says `verified` only where log.csv has a verify step
that exited 0 after the journal's last goal (the initial obligation and the
certificate's shape are checked by each sitting, not kept in the journal).

    .venv/bin/python benchmarks/verify_scale.py genbuf/genbuf_100 --out ~/scale --budget 7200
    .venv/bin/python benchmarks/verify_scale.py --status genbuf/genbuf_100 --out ~/scale
    .venv/bin/python benchmarks/verify_scale.py --certificate-only genbuf/genbuf_90 --out ~/scale
    .venv/bin/python benchmarks/verify_scale.py --remake genbuf/genbuf_90 --out ~/scale

The certificate is kept, not made again: making it again need not give
the same file (the solver races two variable orders, and CUDD's
reordering has a time budget), and the journal is bound to the file's
content.  A journal is also bound to the checker's source, so after a
change to `gr1kit/check` or `gr1kit/logic` (or another z3) it is refused;
this runner then moves it aside (`JOURNAL.<key prefix>`) and the next
invocation starts a new one.  `--remake` makes the certificate again,
after moving the old one and its journal aside (`….replaced-<sha256
prefix>`): the z3 check's cost depends on the output functions a
synthesis happens to choose.
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import datetime
import hashlib
import json
import os
import sys
import tempfile
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from _proc import run_child  # noqa: E402

__all__ = ["default_out", "main"]

DEFAULT_BENCH = os.path.join(os.path.dirname(ROOT), "shared", "benchmarks")


def default_out():
    """The default folder: ``gr1kit-verify-scale`` in the temporary directory."""
    return os.path.join(tempfile.gettempdir(), "gr1kit-verify-scale")


def _paths(out, name):
    """(certificate, journal) of instance `name` in the folder `out`."""
    stem = name.replace("/", "__")
    return (os.path.join(out, stem + ".certificate.json"),
            os.path.join(out, stem + ".journal"))


def _inside(path, root):
    path, root = os.path.realpath(path), os.path.realpath(root)
    return os.path.commonpath([path, root]) == root


def _digest(path):
    """sha256 (hex) of the file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while True:
            block = fh.read(1 << 20)
            if not block:
                return h.hexdigest()
            h.update(block)


def _journal_state(journal):
    """(key, goals, {goal: record}) of a journal file, or None.  A line that
    is not what gr1kit writes (a JSON object; a goal's with its "goal")
    raises ValueError naming the line; a last line without its newline is
    one being written, and is left out."""
    if not os.path.exists(journal):
        return None
    try:
        with open(journal, encoding="utf-8") as fh:
            lines = fh.read().split("\n")[:-1]
    except UnicodeDecodeError as exc:
        raise ValueError(f"not UTF-8 text ({exc.reason})") from None
    recs = []
    for n, line in enumerate(lines, 1):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ValueError(f"line {n}, column {exc.colno}: {exc.msg}") from None
        if not isinstance(rec, dict) or (n > 1 and "goal" not in rec):
            raise ValueError(f"line {n}: not a journal record")
        recs.append(rec)
    if not recs:
        return None
    return recs[0].get("key"), recs[0].get("goals"), {r["goal"]: r for r in recs[1:]}


def _log(out, row):
    path = os.path.join(out, "log.csv")
    new = not os.path.exists(path)
    with open(path, "a", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        if new:
            w.writerow(["utc", "instance", "step", "exit", "wall_s", "peak_rss_mib",
                        "goals_recorded", "goals"])
        w.writerow(row)


def _now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _last_verified(log, name, goals, since):
    """The UTC time of the last row of `log` (the folder's log.csv) in which
    a verify step of `name` exited 0 with all `goals` recorded, no earlier
    than `since` (the journal's last goal), or None."""
    if not os.path.exists(log):
        return None
    found = None
    with open(log, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            try:
                ok = (row["instance"] == name and row["step"] == "verify"
                      and row["exit"] == "0" and int(row["goals_recorded"]) == goals
                      and int(row["goals"]) == goals
                      and datetime.datetime.fromisoformat(row["utc"]) >= since)
            except (KeyError, TypeError, ValueError):
                continue
            if ok:
                found = row["utc"]
    return found


def _status(name, journal, log=None):
    """Where an instance stands.  With `log` (the folder's log.csv), a
    journal holding every goal is said verified only if a verify step
    ended with exit 0 after its last goal: the initial obligation and the
    certificate's shape are checked by that step, not kept in the journal."""
    st = _journal_state(journal)
    if st is None:
        return f"{name}: no journal yet"
    _, goals, done = st
    secs = sum(r.get("seconds", 0.0) for r in done.values())
    left = (goals or 0) - len(done)
    text = (f"{name}: {len(done)}/{goals} goals recorded, {secs / 60:.1f} min of goal"
            f" checks (summed over processes)")
    if log is not None and done and left == 0:
        ats = []
        for g, r in done.items():
            try:
                ats += [datetime.datetime.fromisoformat(r["at"])] if "at" in r else []
            except (TypeError, ValueError):
                raise ValueError(f"goal {g}: \"at\" {r['at']!r} is not an ISO time") from None
        when = _last_verified(log, name, goals, max(ats)) if ats else None
        return text + (f"; verified (the verify step logged at {when} exited 0)" if when
                       else "; the initial obligation is left to the next sitting")
    text += " so far"
    if done and left > 0:
        times = sorted(r.get("seconds", 0.0) for r in done.values())
        median = times[len(times) // 2]
        text += (f"; median goal {median:.0f} s, so about {left * median / 3600:.1f} h of"
                 f" one process for the other {left}")
    return text


def _set_aside(name, cert, journal):
    """Rename an instance's certificate and journal to ``….replaced-<sha256
    prefix of the certificate>``, so that the next step makes the
    certificate again."""
    if not os.path.exists(cert):
        return
    tag = _digest(cert)[:12]
    moved = []
    for src in (cert, journal):
        if os.path.exists(src):
            dst = f"{src}.replaced-{tag}"
            os.replace(src, dst)
            moved.append(dst)
    print(f"{name}: the certificate {tag} and its journal set aside ({', '.join(moved)})",
          flush=True)


@contextlib.contextmanager
def _watching(name, journal, every=10.0):
    """While the body runs, print a line each time the journal records more
    goals (the verify step itself runs quiet, its output captured)."""
    stop = threading.Event()

    def watch():
        seen = None
        while not stop.wait(every):
            try:
                st = _journal_state(journal)
            except (OSError, ValueError):      # a line being written
                continue
            if st is not None and len(st[2]) != seen:
                seen = len(st[2])
                print(f"{name}: {seen}/{st[1]} goals recorded", flush=True)

    th = threading.Thread(target=watch, daemon=True)
    th.start()
    try:
        yield
    finally:
        stop.set()
        th.join()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("instances", nargs="+", help="family/stem, e.g. genbuf/genbuf_100")
    ap.add_argument("--benchmarks", default=DEFAULT_BENCH,
                    help="the benchmark folder (default ../shared/benchmarks next to the"
                         " repository)")
    ap.add_argument("--out", default=None, metavar="DIR",
                    help="folder of the certificates, journals and log.csv, kept between"
                         " sittings; outside the repository (default gr1kit-verify-scale"
                         " in the temporary directory, which a reboot may empty)")
    ap.add_argument("--budget", type=float, default=3600,
                    help="seconds for this invocation's verify step (default 3600)")
    ap.add_argument("--check-timeout", type=float, default=3600,
                    help="seconds for the synthesis and export step (default 3600)")
    ap.add_argument("--jobs", type=int, default=None, help="passed to gr1kit")
    ap.add_argument("--status", action="store_true", help="print where each stands; run nothing")
    ap.add_argument("--certificate-only", action="store_true",
                    help="make the missing certificates; verify nothing")
    ap.add_argument("--remake", action="store_true",
                    help="make the certificate again: the old certificate and its journal"
                         " are renamed aside first (a second synthesis need not give the"
                         " same file, and may give a smaller one)")
    args = ap.parse_args(argv)
    out = args.out or default_out()
    if _inside(out, ROOT):
        print(f"{out}: inside the repository; --out must be a folder outside it",
              file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "log.csv")
    gr1kit = [sys.executable, "-m", "gr1kit"]
    jobs = ["--jobs", str(args.jobs)] if args.jobs else []
    worst = 0
    for name in args.instances:
        spec = os.path.join(args.benchmarks, name + ".slugsin")
        cert, journal = _paths(out, name)
        if args.status:
            try:
                text = _status(name, journal, log)
            except (ValueError, TypeError) as exc:   # TypeError: a field's type edited
                print(f"{journal}: not a journal gr1kit wrote ({exc})", file=sys.stderr)
                worst = max(worst, 2)
                continue
            print(text + ("" if os.path.exists(cert) else " (no certificate yet)"))
            continue
        if not os.path.exists(spec):
            print(f"{name}: no such benchmark {spec}", file=sys.stderr)
            return 2
        if args.remake:
            _set_aside(name, cert, journal)
        if not os.path.exists(cert):
            part = cert + ".part"
            cmd = gr1kit + ["check", spec, "--no-verify", "--certificate", part,
                            "--max-states", "1", "--json", "-q",
                            "--timeout", str(args.check_timeout)] + jobs
            print(f"{name}: synthesis and certificate ({' '.join(cmd[2:])})", flush=True)
            res = run_child(cmd, args.check_timeout + 60, cwd=ROOT)
            _log(out, [_now(), name, "certificate", res.returncode, round(res.wall, 1),
                       round(res.peak_rss_mb, 1), "", ""])
            if res.returncode != 0 or not os.path.exists(part):
                print(f"{name}: certificate step exit {res.returncode}"
                      f" ({(res.stderr or '').strip()[-300:]})")
                worst = max(worst, 1)
                continue
            os.replace(part, cert)
        if args.certificate_only:
            print(f"{name}: certificate {cert} ({os.path.getsize(cert) / 2**20:.1f} MiB)")
            continue
        cmd = gr1kit + ["verify", spec, cert, "--journal", journal, "--json", "-q",
                        "--timeout", str(args.budget)] + jobs
        print(f"{name}: verify ({' '.join(cmd[2:])})", flush=True)
        with _watching(name, journal):
            res = run_child(cmd, args.budget + 60, cwd=ROOT)
        if res.returncode == 2 and "belongs to another check" in (res.stderr or ""):
            st = _journal_state(journal)
            aside = f"{journal}.{(st[0] or 'old')[:12]}" if st else journal + ".old"
            os.replace(journal, aside)
            print(f"{name}: the journal is another checker's (gr1kit/check, gr1kit/logic or"
                  f" z3's version differ from those it was made with); moved to {aside};"
                  " run again")
            worst = max(worst, 1)
            continue
        if res.returncode == 2:     # gr1kit's one-line error, e.g. a journal edited by hand
            _log(out, [_now(), name, "verify", 2, round(res.wall, 1),
                       round(res.peak_rss_mb, 1), "", ""])
            lines = (res.stderr or "").strip().splitlines()
            print(f"{name}: verify step exit 2: {lines[-1] if lines else '(no message)'}",
                  file=sys.stderr)
            worst = max(worst, 2)
            continue
        st = _journal_state(journal)
        recorded, goals = (len(st[2]), st[1]) if st else (0, "")
        _log(out, [_now(), name, "verify", res.returncode, round(res.wall, 1),
                   round(res.peak_rss_mb, 1), recorded, goals])
        if res.returncode == 0:
            print(f"{name}: verified; "
                  + _status(name, journal).split(": ", 1)[1].removesuffix(" so far"))
        elif res.returncode == 4:
            print(f"{name}: FAILED verification: {(res.stdout or '')[:500]}")
            worst = 4
        else:
            print(f"exit {res.returncode}; " + _status(name, journal))
            worst = max(worst, 1 if res.returncode != 3 else 0)
    return worst


if __name__ == "__main__":
    sys.exit(main())
