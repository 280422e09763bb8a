#!/usr/bin/env python3
"""Verify the certificates of the largest benchmark instances, over several runs.

The z3 check of a large certificate (genbuf_70: 78 minutes on two cores;
genbuf_80 and up: hours) does not fit in one sitting, nor always on one
machine.  This runner keeps, per instance, the certificate (xz-compressed,
about a tenth of its size) and the journal of its verification
(`gr1kit verify --journal`, docs/formats/journal.md) in the store
`benchmarks/scale/`, which is committed, so that each invocation goes on
where the last one stopped, on this machine or on a fresh clone:

1. no certificate yet: `gr1kit check FILE --no-verify --certificate CERT`
   (synthesis and the certificate's export; written to a temporary name
   and renamed when complete, so an interrupted export leaves none), then
   compressed into the store;
2. then `gr1kit verify FILE CERT --journal JOURNAL --timeout BUDGET`, on
   the certificate decompressed into the scratch folder
   `benchmarks/results/scale/` (git-ignored): the goals verified are
   recorded in the store's journal as they finish; over the budget the
   run stops (exit 3) and the next invocation goes on.

Each step appends a row to the store's `log.csv` (UTC time, instance,
step, exit code, wall seconds, peak RSS of gr1kit's main process, goals
recorded / goals), and the
last line printed per instance says where it stands: `verified` (exit 0 of a
verify whose goals are all in the journal), `FAILED` (exit 4), or `N/M
goals` so far.  The summed wall seconds of the goals in the journal are the
verification's cost, whatever the number of sittings.  `--status` says
`verified` only where log.csv has a verify step that exited 0 after the
journal's last goal (the initial obligation and the certificate's shape
are checked by each sitting, not kept in the journal).

    .venv/bin/python benchmarks/verify_scale.py genbuf/genbuf_80 --budget 7200
    .venv/bin/python benchmarks/verify_scale.py --certificate-only genbuf/genbuf_90
    .venv/bin/python benchmarks/verify_scale.py --status genbuf/genbuf_80 genbuf/genbuf_90
    .venv/bin/python benchmarks/verify_scale.py --remake --certificate-only genbuf/genbuf_90

The certificate is kept, not made again: making it again need not give
the same file (the solver races two variable orders, and CUDD's
reordering has a time budget), and the journal is bound to the file's
content.  The store keeps the decompressed certificate's sha256 beside it
(`.sha256`); a working copy in the scratch folder that differs from it
is set aside and the store's unpacked.  A certificate made by another
version of gr1kit stays valid (the checker reads it as a file); a
journal is bound to the checker's source, so after a change to
`gr1kit/check` or `gr1kit/logic` the journal is refused and this runner
moves it out of the store, into the scratch folder (`JOURNAL.<key>`),
and starts a new one.

`--remake` makes the certificate again, after moving the store's copy and
its journal into the scratch folder (`….replaced-<sha256 prefix>`; the
store's copy also stays in git's history).  The z3 check's cost depends
on the output functions a synthesis happens to choose: genbuf_90's
second certificate had 1.63 M nodes against 2.18 M and its first goals
took 268-423 s against 848 s (docs/verification.md, "genbuf_90's certificate made again").
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import datetime
import hashlib
import json
import lzma
import os
import sys
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from _proc import run_child  # noqa: E402

DEFAULT_BENCH = os.path.join(os.path.dirname(ROOT), "shared", "benchmarks")


DEFAULT_STORE = os.path.join(HERE, "scale")
DEFAULT_SCRATCH = os.path.join(HERE, "results", "scale")


def _paths(store, scratch, name):
    """(compressed certificate in the store, working copy, journal)."""
    stem = name.replace("/", "__")
    return (os.path.join(store, stem + ".certificate.json.xz"),
            os.path.join(scratch, stem + ".certificate.json"),
            os.path.join(store, stem + ".journal"))


def _digest(path, opener=lambda p: open(p, "rb")):
    """sha256 (hex) of what ``opener(path)`` reads (the file's bytes)."""
    h = hashlib.sha256()
    with opener(path) as fh:
        while True:
            block = fh.read(1 << 20)
            if not block:
                return h.hexdigest()
            h.update(block)


def _sums_path(packed):
    """The store's record of the decompressed certificate's sha256, in
    ``sha256sum``'s format (``xz -dc X.xz | sha256sum`` gives the same)."""
    return packed[:-len(".xz")] + ".sha256"


def _write_sum(packed, digest):
    name = os.path.basename(packed)[:-len(".xz")]
    with open(_sums_path(packed), "w", encoding="utf-8") as fh:
        fh.write(f"{digest}  {name}\n")


def _stored_sum(packed):
    """sha256 of the store's certificate, decompressed: from its ``.sha256``
    file, which is written (by decompressing once) where it is missing."""
    path = _sums_path(packed)
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fh:
            return fh.read().split()[0]
    digest = _digest(packed, lzma.open)
    _write_sum(packed, digest)
    return digest


def _working_copy(name, packed, cert):
    """Make ``cert`` the store's certificate, decompressed.

    A working copy that differs from the store's (another machine's
    certificate pulled into the store, say) is kept aside under
    ``CERT.stale-<sha256 prefix>``, not overwritten, and the store's is
    unpacked: the store's journal is bound to the store's certificate.
    """
    want = _stored_sum(packed)
    if os.path.exists(cert):
        have = _digest(cert)
        if have == want:
            return
        aside = f"{cert}.stale-{have[:12]}"
        os.replace(cert, aside)
        print(f"{name}: the working copy of the certificate differs from the store's;"
              f" kept as {aside}, the store's unpacked", flush=True)
    _unpack(packed, cert)


def _copy(src, dst, opener_in, opener_out):
    """Copy ``src`` to ``dst`` through a temporary name, renamed when whole."""
    part = dst + ".part"
    with opener_in(src) as fin, opener_out(part) as fout:
        while True:
            block = fin.read(1 << 20)
            if not block:
                break
            fout.write(block)
    os.replace(part, dst)


def _compress(cert, packed):
    _copy(cert, packed, lambda p: open(p, "rb"),
          lambda p: lzma.open(p, "wb", preset=6))


def _unpack(packed, cert):
    _copy(packed, cert, lambda p: lzma.open(p, "rb"), lambda p: open(p, "wb"))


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
    """The UTC time of the last row of `log` (the store's log.csv) in which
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
    """Where an instance stands.  With `log` (the store's log.csv), a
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


def _set_aside(name, packed, cert, journal, scratch):
    """Move an instance's certificate (store and working copy) and journal
    into the scratch folder, each named with the certificate's sha256
    prefix, so that the next step makes the certificate again."""
    if not os.path.exists(packed) and not os.path.exists(cert):
        return
    tag = (_stored_sum(packed) if os.path.exists(packed)
           else _digest(cert))[:12]
    moved = []
    for src in (packed, _sums_path(packed), cert, journal):
        if os.path.exists(src):
            dst = os.path.join(scratch, f"{os.path.basename(src)}.replaced-{tag}")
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
    ap.add_argument("instances", nargs="+", help="family/stem, e.g. genbuf/genbuf_80")
    ap.add_argument("--benchmarks", default=DEFAULT_BENCH)
    ap.add_argument("--store", default=DEFAULT_STORE,
                    help="committed folder of compressed certificates, journals and log.csv"
                         " (default benchmarks/scale)")
    ap.add_argument("--scratch", default=DEFAULT_SCRATCH,
                    help="folder for the decompressed certificates and refused journals"
                         " (default benchmarks/results/scale, git-ignored)")
    ap.add_argument("--budget", type=float, default=3600,
                    help="seconds for this invocation's verify step (default 3600)")
    ap.add_argument("--check-timeout", type=float, default=3600,
                    help="seconds for the synthesis and export step (default 3600)")
    ap.add_argument("--jobs", type=int, default=None, help="passed to gr1kit")
    ap.add_argument("--status", action="store_true", help="print where each stands; run nothing")
    ap.add_argument("--certificate-only", action="store_true",
                    help="make the missing certificates; verify nothing")
    ap.add_argument("--remake", action="store_true",
                    help="make the certificate again: the store's certificate and journal"
                         " are moved into the scratch folder first (a second synthesis"
                         " need not give the same file, and may give a smaller one)")
    args = ap.parse_args(argv)
    os.makedirs(args.store, exist_ok=True)
    os.makedirs(args.scratch, exist_ok=True)
    gr1kit = [sys.executable, "-m", "gr1kit"]
    jobs = ["--jobs", str(args.jobs)] if args.jobs else []
    worst = 0
    for name in args.instances:
        spec = os.path.join(args.benchmarks, name + ".slugsin")
        packed, cert, journal = _paths(args.store, args.scratch, name)
        if args.status:
            try:
                text = _status(name, journal, os.path.join(args.store, "log.csv"))
            except (ValueError, TypeError) as exc:   # TypeError: a field's type edited
                print(f"{journal}: not a journal gr1kit wrote ({exc})", file=sys.stderr)
                worst = max(worst, 2)
                continue
            print(text + ("" if os.path.exists(packed) else " (no certificate yet)"))
            continue
        if not os.path.exists(spec):
            print(f"{name}: no such benchmark {spec}", file=sys.stderr)
            return 2
        if args.remake:
            _set_aside(name, packed, cert, journal, args.scratch)
        if os.path.exists(packed):
            _working_copy(name, packed, cert)
        if not os.path.exists(cert):
            part = cert + ".part"
            cmd = gr1kit + ["check", spec, "--no-verify", "--certificate", part,
                            "--max-states", "1", "--json", "-q",
                            "--timeout", str(args.check_timeout)] + jobs
            print(f"{name}: synthesis and certificate ({' '.join(cmd[2:])})", flush=True)
            res = run_child(cmd, args.check_timeout + 60, cwd=ROOT)
            _log(args.store, [_now(), name, "certificate", res.returncode, round(res.wall, 1),
                            round(res.peak_rss_mb, 1), "", ""])
            if res.returncode != 0 or not os.path.exists(part):
                print(f"{name}: certificate step exit {res.returncode}"
                      f" ({(res.stderr or '').strip()[-300:]})")
                worst = max(worst, 1)
                continue
            os.replace(part, cert)
        if not os.path.exists(packed):
            _compress(cert, packed)
            _write_sum(packed, _digest(cert))
        if args.certificate_only:
            print(f"{name}: certificate {packed} ({os.path.getsize(packed) / 2**20:.1f} MiB;"
                  f" {os.path.getsize(cert) / 2**20:.1f} MiB decompressed in {cert})")
            continue
        cmd = gr1kit + ["verify", spec, cert, "--journal", journal, "--json", "-q",
                        "--timeout", str(args.budget)] + jobs
        print(f"{name}: verify ({' '.join(cmd[2:])})", flush=True)
        with _watching(name, journal):
            res = run_child(cmd, args.budget + 60, cwd=ROOT)
        if res.returncode == 2 and "belongs to another check" in (res.stderr or ""):
            st = _journal_state(journal)
            aside = os.path.join(args.scratch, os.path.basename(journal))
            aside = f"{aside}.{(st[0] or 'old')[:12]}" if st else aside + ".old"
            os.replace(journal, aside)
            import z3
            print(f"{name}: the journal is another checker's (gr1kit/check, gr1kit/logic or"
                  f" z3's version, here {z3.get_full_version()}, differ from those it was"
                  f" made with; benchmarks/scale/README.md names its z3); moved to {aside};"
                  " run again")
            worst = max(worst, 1)
            continue
        if res.returncode == 2:     # gr1kit's one-line error, e.g. a journal edited by hand
            _log(args.store, [_now(), name, "verify", 2, round(res.wall, 1),
                            round(res.peak_rss_mb, 1), "", ""])
            lines = (res.stderr or "").strip().splitlines()
            print(f"{name}: verify step exit 2: {lines[-1] if lines else '(no message)'}",
                  file=sys.stderr)
            worst = max(worst, 2)
            continue
        st = _journal_state(journal)
        recorded, goals = (len(st[2]), st[1]) if st else (0, "")
        _log(args.store, [_now(), name, "verify", res.returncode, round(res.wall, 1),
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
