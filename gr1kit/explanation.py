"""Why a specification cannot be met, in the user's own sentences.

:func:`explain` classifies the failure (:data:`CLASS_TITLES`), finds a
subset-minimal core of the user's conjuncts that is already unrealizable
(each pointing back to its file, line and English sentence), and plays
the environment's counter-strategy against the system into a counter-run.
The result is one frozen :class:`Explanation`, which :func:`render` turns
into text for a person and :meth:`Explanation.to_json` into JSON.
:class:`CounterPlay` lets a person play the system against that
counter-strategy (``gr1kit play``).  See ``docs/explain.md``.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

from .logic.printer import to_text
from .logic.semantics import resolve_semantics

__all__ = ["Explanation", "explain", "render", "run_table", "CLASS_TITLES", "CounterPlay"]

#: The class names in plain words.
CLASS_TITLES = {
    "realizable": "nothing to explain",
    "vacuous": "realizable only vacuously: the environment assumptions cannot be met",
    "unsatisfiable_init": "the initial conditions cannot be met",
    "safety": "the environment can force a safety violation",
    "liveness": "the environment can keep a system goal from ever holding (livelock)",
}



@dataclass(frozen=True, eq=False)
class Explanation:
    """Why a specification fails, ready to print.

    Wraps the solver's :class:`~gr1kit.symbolic.Diagnosis` (the class, the
    core, the vacuity verdict, the search's counts) with what the user
    reads: the counter-run, z3's findings on the initial conditions and
    assumptions, and a summary in plain words.

    Attributes
    ----------
    diagnosis : gr1kit.symbolic.Diagnosis
    spec : GR1Spec
    counter_run : CounterRun or None
    env_core : tuple of str
        When the environment assumptions cannot be met: a minimal set of
        them that already cannot (``env_core_by`` says how it was found;
        z3's core when it has one, else the diagnosis's).
    env_core_by : str
        ``"z3"`` (contradictory init, or no first move) or ``"fixpoint"``.
    init_input : dict or None
        For ``unsatisfiable_init``: the initial input (found by z3) after
        which no initial output exists.
    summary : str
        One paragraph in plain words.
    seconds : dict
    counter_strategy : CounterStrategy or None
        For exporting the explicit automaton and for :class:`CounterPlay`;
        the game the environment wins is the core's, played against the
        full specification's system.
    game : Game
        The full specification's BDD game.
    """

    diagnosis: object
    spec: object
    counter_run: object = None
    env_core: tuple = ()
    env_core_by: str = ""
    init_input: dict | None = None
    summary: str = ""
    seconds: dict = field(default_factory=dict)
    counter_strategy: object = None
    game: object = None

    @property
    def class_(self) -> str:
        """One of the keys of :data:`CLASS_TITLES`."""
        return self.diagnosis.class_

    @property
    def core(self) -> tuple:
        """System conjunct ids of the subset-minimal unrealizable core."""
        return self.diagnosis.core

    @property
    def background(self) -> tuple:
        """Conjuncts kept in every candidate (robotics: the sys init)."""
        return self.diagnosis.background

    @property
    def semantics(self) -> str:
        return self.diagnosis.semantics

    @property
    def realizable(self) -> bool:
        return self.diagnosis.realizable

    @property
    def env_vacuous(self) -> bool:
        return self.diagnosis.env_vacuous

    @property
    def stats(self) -> dict:
        """Realizability questions asked and fixpoints run for the core."""
        return {"realizability_questions": self.diagnosis.queries,
                "fixpoints": self.diagnosis.solves}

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

    def explicit_counter_strategy(self, max_states: int = 10_000):
        """The counter-strategy as an explicit automaton (its ``doc`` is a
        ``gr1kit-counterstrategy`` document, docs/explain.md), or None when
        the specification is realizable."""
        if self.counter_strategy is None:
            return None
        from .symbolic import extract_counter
        return extract_counter(self.counter_strategy, self.game, max_states)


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


def explain(spec, semantics: str | None = None, backend: str = "auto",
            max_steps: int = 10_000) -> Explanation:
    """Explain ``spec``: class, core, counter-run.

    Parameters
    ----------
    spec : GR1Spec
    semantics : {"standard", "robotics"}, optional
        Default: the specification's, else ``standard``.
    backend : {"auto", "cudd", "autoref"}
    max_steps : int
        Bound on the counter-run.

    Returns
    -------
    Explanation
        Guarantees: the core is unrealizable (with every environment
        assumption) and every proper subset of it is realizable; each id
        names a conjunct of ``spec``, whose source is the user's line.

    Notes
    -----
    The BDD game is encoded once; every realizability question of the core
    search reuses its conjunct BDDs and warm-starts the fixpoint
    (:func:`gr1kit.symbolic.diagnose`).  z3 (:mod:`gr1kit.check.unsat`)
    finds the unsatisfiable initial conditions and environment
    assumptions; its cores are then minimised by realizability checks.
    """
    from .check.unsat import env_init_core, env_step_core, init_core, init_witness
    from .symbolic import counter_run, counter_strategy, diagnose, encode_spec, subgame

    semantics = resolve_semantics(semantics, spec.semantics)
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
        diagnosis=d, spec=spec, counter_run=run, env_core=env_core, env_core_by=env_by,
        init_input=init_input, summary=summary,
        seconds={**seconds, **{f"diagnose.{k}": v for k, v in d.seconds.items()}},
        counter_strategy=cs, game=game)


def run_table(spec, run) -> list:
    """The counter-run as lines of a text table (one row per step)."""
    env = [v.name for v in spec.env_vars]
    sys_ = [v.name for v in spec.sys_vars]
    if run.end == "no_initial":
        return [f"  step 0: the environment starts with {_fmt_assign(run.final_input)};"
                " no initial value of the system's variables is allowed."]
    head = ["step"] + env + ["|"] + sys_ + ["|", "goals met on the move from here"]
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
        n = len(run.steps)
        out.append(f"  (stopped after {n} step{'' if n == 1 else 's'} without repeating a"
                   " state)")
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




class CounterPlay:
    """The system's side of a play against an explanation's counter-strategy.

    The environment picks its inputs by the counter-strategy; the caller
    (a person at ``gr1kit play``) picks the system's moves among
    :meth:`moves`.  States and moves are assignments of the game's bits;
    :meth:`values` reads them as the specification's variables.

    Raises
    ------
    ValueError
        The explanation has no counter-strategy (realizable).
    """

    def __init__(self, explanation: Explanation):
        if explanation.counter_strategy is None:
            raise ValueError("a realizable specification has no counter-strategy to play")
        self.explanation = explanation
        self._cs = explanation.counter_strategy
        self._game = explanation.game
        self._memory = (0, 0)

    def start(self):
        """``(first input, initial states)``: the environment's first input
        and the system's initial states allowed with it (sorted)."""
        from .symbolic.counter import decode, losing_initial
        x0, starts = losing_initial(self._cs, self._game)
        return x0, sorted(starts, key=lambda s: _order(decode(self._game, s, owner="sys")))

    def values(self, a: dict, primed: bool = False, owner=None) -> dict:
        """The variables' values in assignment ``a`` (of ``owner``'s bits)."""
        from .symbolic.counter import decode
        return decode(self._game, a, primed=primed, owner=owner)

    def environment_moves(self, a: dict) -> dict:
        """The environment's next input from state ``a`` (its counter-strategy)."""
        from .symbolic.counter import env_input
        xp, self._memory = env_input(self._cs, a, self._memory)
        return xp

    def moves(self, a: dict, xp: dict, limit: int | None = None) -> list:
        """The system's legal moves after input ``xp`` in state ``a``
        (sorted, at most about ``limit``)."""
        from .symbolic.counter import legal_moves
        options = legal_moves(self._game, a, xp, limit=limit)
        return sorted(options, key=lambda o: _order(self.values(o, primed=True, owner="sys")))

    def matching_move(self, a: dict, xp: dict, values: dict):
        """A legal move with the given variable values, or None."""
        from .symbolic.counter import matching_move
        return matching_move(self._game, a, xp, values)

    def step(self, a: dict, xp: dict, yp: dict):
        """Take move ``yp``: ``(next state, env goals met, sys goals met)``."""
        from .symbolic.counter import goals_met, update_memory
        full = {**a, **xp, **yp}
        env_g, sys_g = goals_met(self._game, full)
        self._memory = update_memory(self._cs, a, xp, yp, self._memory)
        return {k[:-1]: v for k, v in {**xp, **yp}.items()}, env_g, sys_g

    def key(self, a: dict) -> tuple:
        """A hashable key of state ``a`` (to see a state repeat)."""
        from .symbolic.counter import state_key
        return state_key(self._game, a)


def _order(d: dict) -> tuple:
    """Moves are listed in this order: by values, variables in declaration order."""
    return tuple(int(v) for v in d.values())
