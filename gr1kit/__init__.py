"""gr1kit: provably correct high-level robot behaviour on partly known maps."""
__version__ = "0.1.0"

import sys as _sys

if "dataclasses" not in _sys.modules:
    # dataclasses imports inspect only to write the docstring of a class
    # without one: gr1kit's have theirs (gr1kit/_on_use.py).
    from ._on_use import importing as _importing
    _importing(lambda: __import__("dataclasses"), ("inspect",))
    del _importing
del _sys
