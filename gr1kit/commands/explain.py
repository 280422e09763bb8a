"""``gr1kit explain FILE``: why a specification cannot be met.

Prints the class of the failure in plain words, a subset-minimal core of
the user's own lines (``file:line: text``, and the English sentence a line
came from), and a counter-run as a table of steps.  See ``docs/explain.md``.

Exit codes: 0 when it explained the specification, also when there is
nothing to explain (realizable, possibly vacuously: a message says so);
2 bad input; 3 over budget.  1 is not used: ``explain`` answers a question
rather than deciding one (``check`` decides).
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field

from ..errors import InputError
from ._common import (add_spec_arguments, add_timeout_argument, check_output_paths,
                      dumps_document, run_releasing_games, warn, within_budget,
                      write_output)
from ..logic.printer import to_text

__all__ = ["add_parser", "run", "Explanation", "explain_spec", "render",
           "run_table", "CLASS_TITLES"]

#: The class names in plain words.
CLASS_TITLES = {
    "realizable": "realizable: nothing to explain",
    "vacuous": "realizable only vacuously: the environment assumptions cannot be met",
    "unsatisfiable_init": "the initial conditions cannot be met",
    "safety": "the environment can force a safety violation",
    "liveness": "the environment can keep a system goal from ever holding (livelock)",
}


def add_parser(sub):
    p = sub.add_parser("explain", help="say why a specification is unrealizable",
                       description="Explain why FILE's specification cannot be met: the"
                       " class of the failure, a minimal core of your lines that already"
                       " conflict, and a counter-run of the environment.")
    add_spec_arguments(p)
    p.add_argument("--counterstrategy", metavar="OUT.json",
                   help="write the explicit counter-strategy (docs/explain.md)")
    p.add_argument("--dot", metavar="OUT.dot", help="write the explicit counter-strategy as DOT")
    p.add_argument("--max-states", type=int, default=10_000,
                   help="bound on the explicit counter-strategy (default 10000)")
    p.add_argument("--max-steps", type=int, default=10_000,
                   help="bound on the counter-run (default 10000)")
    p.add_argument("--backend", choices=("auto", "cudd", "autoref"), default="auto",
                   help="BDD package (default: dd.cudd, else dd.autoref)")
    add_timeout_argument(p)
    p.set_defaults(run=run)


@dataclass(frozen=True, eq=False)
class Explanation:
    """Why a specification fails, ready to print.

    Attributes
    ----------
    class_ : str
        One of :data:`gr1kit.symbolic.core.CLASSES`.
    core : tuple of str
        Conjunct ids of the subset-minimal unrealizable core (system
        conjuncts; for ``vacuous``, empty: see ``env_core``).
    semantics : str
    counter_run : CounterRun or None
    realizable, env_vacuous : bool
    background : tuple of str
        Conjuncts kept in every candidate (robotics: the sys init).
    env_core : tuple of str
        When the environment assumptions cannot be met: a minimal set of
        them that already cannot (``env_core_by`` says how it was found).
    env_core_by : str
        ``"z3"`` (contradictory init, or no first move) or ``"fixpoint"``.
    init_input : dict or None
        For ``unsatisfiable_init``: the initial input (found by z3) after
        which no initial output exists.
    summary : str
        One paragraph in plain words.
    spec : GR1Spec
    stats, seconds : dict
    counter_strategy : CounterStrategy or None
        For exporting the explicit automaton; the game the environment wins
        is the core's, played against the full specification's system.
    """

    class_: str
    core: tuple
    semantics: str
    counter_run: object
    realizable: bool
    env_vacuous: bool
    background: tuple = ()
    env_core: tuple = ()
    env_core_by: str = ""
    init_input: dict | None = None
    summary: str = ""
    spec: object = None
    stats: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)
    counter_strategy: object = None
    game: object = None

    def core_lines(self, ids=None) -> list:
        """``[{"id", "where", "text", "sentence"}]`` of ``ids`` (default: the core)."""
        out = []
        for cid in (self.core if ids is None else ids):
            c = self.spec.conjunct(cid)
            s = c.source
            out.append({"id": cid, "where": s.where(),
                        "text": s.text if s.text is not None else to_text(c.formula),
                        "sentence": s.sentence})
        return out

    def to_json(self) -> dict:
        run = self.counter_run
        return {
            "file": self.spec.name, "class": self.class_, "title": CLASS_TITLES[self.class_],
            "semantics": self.semantics, "realizable": self.realizable,
            "env_vacuous": self.env_vacuous,
            "core": list(self.core), "core_lines": self.core_lines(),
            "background": list(self.background),
            "env_core": list(self.env_core), "env_core_by": self.env_core_by or None,
            "env_core_lines": self.core_lines(self.env_core),
            "init_input": self.init_input,
            "counter_run": run.to_json() if run is not None else None,
            "summary": self.summary,
            "stats": self.stats,
            "seconds": {k: round(v, 4) for k, v in self.seconds.items()},
        }


def _fmt_val(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    return str(v)


def _fmt_assign(d: dict) -> str:
    return ", ".join(f"{k}={_fmt_val(v)}" for k, v in d.items())


def _shorten(text: str, width: int) -> str:
    text = " ".join(text.split())
    return text if len(text) <= width else text[:width - 1] + "\u2026"


def _name_line(spec, cid) -> str:
    c = spec.conjunct(cid)
    text = c.source.text if c.source.text is not None else to_text(c.formula)
    s = c.source.sentence
    return f"{cid} ({_shorten(s, 80)!r})" if s else f"{cid} `{_shorten(text, 48)}`"


def _names(spec, ids) -> str:
    items = [_name_line(spec, i) for i in ids]
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def _summary(spec, class_, core, run, env_core, init_input, semantics) -> str:
    if class_ == "realizable":
        return ("The specification is realizable: a system strategy meets every guarantee"
                " whenever the environment meets its assumptions. Nothing to explain"
                " (`gr1kit check` extracts and verifies the controller).")
    if class_ == "vacuous":
        why = (f" {_names(spec, env_core)} cannot all hold" if env_core else
               " they cannot hold together")
        return ("The specification is realizable, but only vacuously: the environment"
                f" assumptions cannot be met —{why} — so every system 'wins' by default"
                " and the controller is meaningless. Fix the assumptions.")
    where = "" if run is None or not run.steps else (
        f" (counter-run: {len(run.steps)} step{'s' if len(run.steps) != 1 else ''})")
    if class_ == "unsatisfiable_init":
        inp = f" {_fmt_assign(init_input)}" if init_input else " an allowed value"
        return (f"The initial conditions cannot be met: when the environment starts with{inp},"
                " which its initial assumptions allow, no initial value of the system's"
                f" variables satisfies {_names(spec, core)} together.")
    if class_ == "safety":
        return ("The environment can force a safety violation: by moves its assumptions"
                " allow, it drives the play to a state where it has a legal input after"
                " which the system has no move satisfying"
                f" {_names(spec, [c for c in core if c.startswith('SYS_TRANS')] or core)}"
                f" together{where}. Liveness plays no part: the conflict is among"
                " the lines of the core.")
    goals = [g for g in (run.blocked_goals if run else ()) if g in core] or \
        [c for c in core if spec.conjunct(c) in spec.sys_liveness]
    return ("The environment can keep the goal"
            f"{'s' if len(goals) > 1 else ''} {_names(spec, goals)} from ever holding"
            " (a livelock): while meeting every one of its assumptions, it can answer"
            " any system strategy so that the play loops forever without reaching"
            f" {'them' if len(goals) > 1 else 'it'}{where}. The guarantees of the core"
            " cannot be met together with the assumptions.")


def explain_spec(spec, semantics: str = "standard", backend: str = "auto",
                 max_steps: int = 10_000) -> Explanation:
    """Explain ``spec``: class, core, counter-run.

    The BDD game is encoded once; every realizability question of the core
    search reuses its conjunct BDDs and warm-starts the fixpoint
    (:mod:`gr1kit.symbolic.core`).  z3 (:mod:`gr1kit.check.unsat`) finds the
    unsatisfiable initial conditions and environment assumptions; its cores
    are then minimised by realizability checks.
    """
    from ..check.unsat import env_init_core, env_step_core, init_core, init_witness
    from ..symbolic import encode_spec
    from ..symbolic.core import diagnose, subgame
    from ..symbolic.counter import counter_run, counter_strategy

    seconds = {}
    t = time.perf_counter()
    game = encode_spec(spec, backend=backend)
    seconds["encode"] = time.perf_counter() - t
    t = time.perf_counter()
    hint = init_input = None
    if semantics == "standard":
        init_input = init_witness(spec)
        if init_input is not None:
            hint = init_core(spec, init_input)
    seconds["z3_init"] = time.perf_counter() - t
    t = time.perf_counter()
    d = diagnose(game, semantics, hint=hint)
    seconds["diagnose"] = time.perf_counter() - t
    env_core, env_by = d.env_core, "fixpoint" if d.env_core else ""
    if d.env_vacuous:
        t = time.perf_counter()
        z3_core = env_init_core(spec) or env_step_core(spec)
        if z3_core:
            env_core, env_by = z3_core, "z3"
        seconds["z3_env"] = time.perf_counter() - t
    if d.class_ != "unsatisfiable_init":
        init_input = None
    run = cs = None
    if not d.realizable:
        t = time.perf_counter()
        cs = counter_strategy(subgame(game, d.core + d.background), semantics)
        seconds["counter_strategy"] = time.perf_counter() - t
        t = time.perf_counter()
        run = counter_run(cs, game, max_steps=max_steps)
        seconds["counter_run"] = time.perf_counter() - t
        if init_input is None and run.end == "no_initial":
            init_input = run.final_input
    summary = _summary(spec, d.class_, d.core, run, env_core, init_input, semantics)
    return Explanation(
        class_=d.class_, core=d.core, semantics=semantics, counter_run=run,
        realizable=d.realizable, env_vacuous=d.env_vacuous, background=d.background,
        env_core=env_core, env_core_by=env_by, init_input=init_input, summary=summary,
        spec=spec, stats={"realizability_questions": d.queries, "fixpoints": d.solves},
        seconds={**seconds, **{f"diagnose.{k}": v for k, v in d.seconds.items()}},
        counter_strategy=cs, game=game)


def run_table(spec, run) -> list:
    """The counter-run as lines of a text table (one row per step)."""
    env = [v.name for v in spec.env_vars]
    sys_ = [v.name for v in spec.sys_vars]
    if run.end == "no_initial":
        return [f"  step 0: the environment starts with {_fmt_assign(run.final_input)};"
                " no initial value of the system's variables is allowed."]
    head = ["step"] + env + ["|"] + sys_ + ["|", "goals met by the next move"]
    rows = []
    for k, s in enumerate(run.steps):
        mark = f"{k}" + ("*" if run.loop_start == k else "")
        met = ", ".join(list(s.env_goals) + list(s.sys_goals)) or "-"
        if run.end == "deadlock" and k == len(run.steps) - 1:
            met = "(no legal move: see below)"
        rows.append([mark] + [_fmt_val(s.env[n]) for n in env] + ["|"]
                    + [_fmt_val(s.sys[n]) for n in sys_] + ["|", met])
    widths = [max(len(r[c]) for r in [head] + rows) for c in range(len(head))]
    fmt = lambda r: "  " + "  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip()  # noqa: E731
    out = [fmt(head)] + [fmt(r) for r in rows]
    if run.end == "deadlock":
        out.append(f"  then the environment picks {_fmt_assign(run.final_input)}, which its"
                   " assumptions allow, and no move of the system satisfies its safety"
                   " guarantees: deadlock.")
    elif run.end == "loop":
        blocked = ", ".join(run.blocked_goals) or "-"
        out.append(f"  after step {len(run.steps) - 1} the play returns to step"
                   f" {run.loop_start}* and repeats forever; never met in the loop: {blocked}.")
    else:
        out.append(f"  (stopped after {len(run.steps)} steps without repeating a state)")
    return out


def render(ex: Explanation) -> str:
    """The explanation as text for a person."""
    spec = ex.spec
    name = os.path.basename(spec.name)
    verdict = "REALIZABLE" if ex.realizable else "UNREALIZABLE"
    lines = [f"{name}: {verdict}: {CLASS_TITLES[ex.class_]} ({ex.semantics} semantics)", ""]
    lines.append(ex.summary)
    if ex.env_vacuous and ex.class_ != "vacuous":
        lines += ["", "warning: the environment assumptions cannot be met either, so even"
                  " a repaired system side would hold only vacuously."]
    if ex.env_vacuous and ex.env_core:
        how = "z3 unsat core" if ex.env_core_by == "z3" else "minimal by fixpoint checks"
        lines += ["", f"Assumptions that cannot be met together ({how}):"]
        lines += _line_list(ex, ex.env_core)
    if ex.core:
        n_env = sum(len(spec.part(p)) for p in ("env_init", "env_safety", "env_liveness"))
        bg = (f" and the {len(ex.background)} initial conditions (robotics semantics:"
              " the system may start in any state they allow)") if ex.background else ""
        ranges = " and the declared ranges of the variables" if any(
            not v.is_bool for v in spec.variables) else ""
        env_text = ("no environment assumptions" if n_env == 0 else
                    "the one environment assumption" if n_env == 1 else
                    f"all {n_env} environment assumptions")
        drop = ("without it the specification is realizable" if len(ex.core) == 1 else
                "dropping any one of them makes the rest realizable")
        lines += ["", f"Core: with {env_text}{ranges}{bg}, {_count(len(ex.core), 'line')}"
                  f" already unrealizable, and {drop} ({ex.semantics} semantics):"]
        lines += _line_list(ex, ex.core)
    if ex.counter_run is not None:
        lines += ["", "Counter-run (environment inputs chosen by its counter-strategy; the"
                  " system plays its best legal moves; * marks where the loop starts):"]
        lines += run_table(spec, ex.counter_run)
    q = ex.stats
    total = sum(v for k, v in ex.seconds.items() if "." not in k)
    lines += ["", f"explain: {q.get('realizability_questions', 0)} realizability questions,"
              f" {q.get('fixpoints', 0)} fixpoints run, {total:.2f}s"]
    return "\n".join(lines)


def _count(n: int, word: str) -> str:
    return f"this {word} is" if n == 1 else f"these {n} {word}s are"


def _line_list(ex, ids) -> list:
    out = []
    for d in ex.core_lines(ids):
        out.append(f"  {d['where']}: {_shorten(d['text'], 120)}    [{d['id']}]")
        if d["sentence"]:
            out.append(f"      \"{d['sentence']}\"")
    return out


def run(args) -> int:
    """Run the command; see the module docstring for exit codes."""
    return within_budget(args, lambda: run_releasing_games(_run, args), "explain",
                         lambda: {"file": args.file, "over_budget": True, "phase": "explain"})


def _run(args, keep: list) -> int:
    from ..formats import load_spec, spec_semantics
    if args.max_states < 1 or args.max_steps < 1:
        raise InputError("--max-states and --max-steps must be positive")
    check_output_paths(("--counterstrategy", args.counterstrategy), ("--dot", args.dot))
    spec = load_spec(args.file, warn=warn)
    semantics = args.semantics or spec_semantics(args.file) or "standard"
    ex = explain_spec(spec, semantics, backend=args.backend, max_steps=args.max_steps)
    keep.append(ex)
    notes = []
    if args.counterstrategy or args.dot:
        if ex.counter_strategy is None:
            notes.append("no counter-strategy written: the specification is realizable")
        else:
            from ..symbolic.counter import extract_counter
            explicit = extract_counter(ex.counter_strategy, ex.game, args.max_states)
            if not explicit.complete:
                notes.append("no counter-strategy written: " + explicit.reason)
            else:
                if args.counterstrategy:
                    write_output(args.counterstrategy, dumps_document(explicit.doc))
                if args.dot:
                    from ..formats.dot import counterstrategy_to_dot
                    write_output(args.dot, counterstrategy_to_dot(explicit.doc))
    if args.json:
        doc = ex.to_json()
        doc["file"] = args.file
        if notes:
            doc["notes"] = notes
        print(json.dumps(doc, indent=1))
    else:
        print(render(ex))
        for n in notes:
            print(f"note: {n}")
    return 0
