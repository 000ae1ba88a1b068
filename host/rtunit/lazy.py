"""Names of a package imported from its submodules on first use (PEP 562).

``__getattr__, __dir__ = lazy_exports(__name__, globals(), {"name": "submodule", ...})`` in a
package's ``__init__`` makes ``package.name`` import ``package.submodule`` only when first read,
so that loading the package (``python -m rtunit.protocol``, or a subpackage that another
one needs while it loads) does not load everything it exports.
"""

import importlib
from typing import Callable


def lazy_exports(package: str, namespace: dict, exports: dict) -> tuple[Callable, Callable]:
    """The module ``__getattr__`` and ``__dir__`` of a package exporting ``exports``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    namespace : dict
        The package's ``globals()``: a name read once is cached there.
    exports : dict
        Exported name -> submodule (relative to the package) that defines it.
    """
    def __getattr__(name: str):
        mod = exports.get(name)
        if mod is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{mod}", package), name)
        namespace[name] = value
        return value

    def __dir__() -> list:
        return sorted({*namespace, *exports})

    return __getattr__, __dir__
