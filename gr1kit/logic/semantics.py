"""The initial-condition semantics of a GR(1) specification, named once.

``standard``
    ``forall x. (exists y. env_init) -> exists y. (env_init & sys_init & Z)``:
    for every initial input the environment may give, the system picks an
    initial output (slugs' default).
``robotics``
    ``forall x, y. (env_init & sys_init) -> Z``: every initial state the
    initial conditions allow is winning (LTLMoP's, slugs'
    ``--sysInitRoboticsSemantics``).

``docs/solver.md`` says how each is decided; the z3 checker
(``gr1kit/check``) reads the same names.
"""
from __future__ import annotations

__all__ = ["SEMANTICS", "DEFAULT_SEMANTICS", "check_semantics", "resolve_semantics"]

SEMANTICS = ("standard", "robotics")
DEFAULT_SEMANTICS = "standard"


def check_semantics(name: str) -> str:
    """Return ``name`` if it is one of :data:`SEMANTICS`.

    Raises
    ------
    ValueError
        Naming the valid choices.

    Examples
    --------
    >>> check_semantics("robotics")
    'robotics'
    >>> check_semantics("ltlmop")
    Traceback (most recent call last):
    ...
    ValueError: unknown semantics 'ltlmop'; choose one of standard, robotics
    """
    if name not in SEMANTICS:
        raise ValueError(f"unknown semantics {name!r}; choose one of {', '.join(SEMANTICS)}")
    return name


def resolve_semantics(*choices) -> str:
    """The first of ``choices`` that is not None (each checked), else
    :data:`DEFAULT_SEMANTICS`: an option given by the user, then what the
    specification says, then the default.

    >>> resolve_semantics(None, "robotics")
    'robotics'
    >>> resolve_semantics(None, None)
    'standard'
    """
    for c in choices:
        if c is not None:
            return check_semantics(c)
    return DEFAULT_SEMANTICS
