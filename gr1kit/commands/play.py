"""``gr1kit play FILE``: play the system against the environment's counter-strategy.

Like LTLMoP's mopsy and slugs' interactive simulator: at each step the
environment (driven by the counter-strategy of ``gr1kit explain``) picks
its input, the legal moves of the system are listed, and you pick one: by
its number, or by values (``x=1 y=0``; variables left out take any legal
value).  ``q`` quits, ``?`` repeats the help.

Moves come from the terminal, from ``--moves "1; 2; x=1 y=0"``, or from
standard input (one per line) when it is not a terminal, so a play can be
scripted and tested.  The play ends when you have no legal move (the
environment forced a safety violation), when the moves run out, or after
``--max-steps``.  When a state repeats, the goals you met since are shown:
a loop that misses a goal is the livelock the environment aims for.

Exit codes: 0 (also for a realizable specification: there is nothing to
play against, and a message says so), 2 bad input or an unusable move in
``--moves``.
"""
from __future__ import annotations

import os
import sys

from ..errors import InputError
from ._common import add_spec_arguments, plural, warn

__all__ = ["add_parser", "run", "parse_move"]

_HELP = ("Pick a move by its number, or give values like `x=1 y=0` (unnamed"
         " variables take any legal value); `q` quits.")


def add_parser(sub):
    p = sub.add_parser("play", help="play the system against the environment's counter-strategy",
                       description="Play the system of FILE's unrealizable specification"
                       " against the environment's winning counter-strategy.")
    add_spec_arguments(p, json_output=False)
    p.add_argument("--moves", metavar="MOVES",
                   help="the system's moves, separated by ';' (numbers or values), instead"
                   " of reading them from the terminal or standard input")
    p.add_argument("--max-steps", type=int, default=1000,
                   help="stop after this many steps (default 1000)")
    p.add_argument("--show", type=int, default=16, metavar="N",
                   help="list at most N legal moves per step (default 16)")
    p.add_argument("--backend", choices=("auto", "cudd", "autoref"), default="auto",
                   help="BDD package (default: dd.cudd, else dd.autoref)")
    p.set_defaults(run=run)


def parse_move(text: str, n_listed: int, sys_vars: dict):
    """Read one move: ``("quit",)``, ``("help",)``, ``("index", k)`` or
    ``("values", {name: value})``.

    Raises
    ------
    ValueError
        With a one-line reason.
    """
    t = text.strip()
    if t in ("q", "quit", "exit"):
        return ("quit",)
    if t in ("?", "h", "help", ""):
        return ("help",)
    if t.isdigit():
        k = int(t)
        if not 1 <= k <= n_listed:
            raise ValueError(f"no move {k}; pick 1..{n_listed} or give values")
        return ("index", k - 1)
    values = {}
    for item in t.replace(",", " ").replace("&", " ").split():
        if "=" not in item:
            raise ValueError(f"cannot read {item!r}: expected name=value")
        name, _, val = item.partition("=")
        name = name.strip()
        if name not in sys_vars:
            raise ValueError(f"{name!r} is not a system variable; they are:"
                             f" {', '.join(sys_vars)}")
        v = sys_vars[name]
        low = val.strip().lower()
        if v.is_bool:
            if low not in ("0", "1", "true", "false"):
                raise ValueError(f"{name} is Boolean: give 0 or 1")
            values[name] = low in ("1", "true")
        else:
            try:
                values[name] = int(low)
            except ValueError:
                raise ValueError(f"{name} is an integer in {v.lo}..{v.hi}") from None
            if not v.lo <= values[name] <= v.hi:
                raise ValueError(f"{name} is an integer in {v.lo}..{v.hi}")
    return ("values", values)


def _fmt(d: dict) -> str:
    return " ".join(f"{k}={int(v) if isinstance(v, bool) else v}" for k, v in d.items()) or "-"


class _Moves:
    """Where the moves come from: a list, a pipe, or a person."""

    def __init__(self, args):
        self.scripted = args.moves is not None or not sys.stdin.isatty()
        self.items = None
        if args.moves is not None:
            self.items = [m for m in args.moves.replace("\n", ";").split(";") if m.strip()]

    def next(self, prompt):
        if self.items is not None:
            if not self.items:
                return None
            m = self.items.pop(0)
            print(f"{prompt}{m.strip()}")
            return m
        if self.scripted:
            line = sys.stdin.readline()
            if not line:
                return None
            print(f"{prompt}{line.strip()}")
            return line
        try:
            return input(prompt)
        except EOFError:
            return None


def run(args) -> int:
    """Run the command; see the module docstring for exit codes."""
    from ..explanation import CLASS_TITLES, CounterPlay, explain
    from ..tasks import load_spec

    if args.max_steps < 1 or args.show < 1:
        raise InputError("--max-steps and --show must be positive")
    spec = load_spec(args.file, warn=warn)
    ex = explain(spec, args.semantics, backend=args.backend, max_steps=1)
    semantics = ex.semantics
    name = os.path.basename(args.file)
    if ex.counter_strategy is None:
        print(f"{name}: {CLASS_TITLES[ex.class_]}; there is no counter-strategy to play"
              " against.")
        return 0
    play = CounterPlay(ex)
    sys_vars = {v.name: v for v in spec.sys_vars}
    moves_in = _Moves(args)
    print(f"{name}: {CLASS_TITLES[ex.class_]} ({semantics} semantics).")
    print("You play the system; the environment plays its counter-strategy, built from"
          f" the core {', '.join(ex.core)}.")
    print(_HELP)
    x0, starts = play.start()
    print(f"\nThe environment starts with: {_fmt(play.values(x0, owner='env'))}")
    if not starts:
        print("No initial value of your variables satisfies the initial conditions:"
              " the environment wins before the first move.")
        return 0

    def choose(options, what, describe):
        """Let the player pick one of ``options``; None when the moves run out."""
        shown = options[:args.show]
        print(f"Your {what} ({len(options)}{'+' if len(options) > len(shown) else ''} legal):")
        for k, o in enumerate(shown, 1):
            print(f"  {k:>3}. {describe(o)}")
        while True:
            text = moves_in.next("> ")
            if text is None:
                return None
            try:
                m = parse_move(text, len(shown), sys_vars)
            except ValueError as exc:
                if moves_in.scripted:
                    raise InputError(f"move {text.strip()!r}: {exc}") from None
                print(f"  {exc}")
                continue
            if m[0] == "quit":
                return None
            if m[0] == "help":
                print("  " + _HELP)
                continue
            if m[0] == "index":
                return shown[m[1]]
            got = match(m[1])
            if got is None:
                if moves_in.scripted:
                    raise InputError(f"move {text.strip()!r}: not a legal move here")
                print("  not a legal move here")
                continue
            return got

    if semantics == "standard" and len(starts) > 1:
        match = lambda vals: next((s for s in starts  # noqa: E731
                                   if all(play.values(s, owner="sys")[k] == v
                                          for k, v in vals.items())), None)
        a = choose(starts, "initial values", lambda s: _fmt(play.values(s, owner="sys")))
        if a is None:
            print("(stopped before the first step)")
            return 0
    else:
        a = starts[0]
        print(f"You start with: {_fmt(play.values(a, owner='sys'))}")
    seen = {}
    history = []   # sys goal ids met per step
    for step in range(args.max_steps):
        key = play.key(a)
        if key in seen:
            since = set(g for gs in history[seen[key]:] for g in gs)
            missed = [c.id for c in spec.sys_liveness if c.id not in since]
            print(f"  (back in the state of step {seen[key]}; goals met since then:"
                  f" {', '.join(sorted(since)) or 'none'}"
                  + (f"; never: {', '.join(missed)}" if missed else "") + ")")
        seen[key] = step
        print(f"\nstep {step}: env {_fmt(play.values(a, owner='env'))} |"
              f" sys {_fmt(play.values(a, owner='sys'))}")
        xp = play.environment_moves(a)
        print(f"The environment moves: {_fmt(play.values(xp, primed=True, owner='env'))}")
        options = play.moves(a, xp, limit=args.show * 64)
        if not options:
            print("You have no legal move: every choice violates a safety guarantee."
                  " The environment wins (a forced safety violation).")
            return 0
        match = lambda vals: play.matching_move(a, xp, vals)  # noqa: E731
        yp = choose(options, "moves", lambda o: _fmt(play.values(o, primed=True,
                                                                  owner="sys")))
        if yp is None:
            print(f"(stopped after {plural(step, 'step')})")
            return 0
        a, env_g, sys_g = play.step(a, xp, yp)
        history.append(sys_g)
        if env_g or sys_g:
            print(f"  goals met by this move: {', '.join(env_g + sys_g)}")
    print(f"(stopped after --max-steps {args.max_steps})")
    return 0
