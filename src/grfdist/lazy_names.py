"""Names of a package loaded on first use, so that importing the package stays cheap
(``grfdist --help`` imports neither numpy nor the package's modules; ``grfdist
strategies`` not pandas, scipy or matplotlib): a package maps each name to the
submodule that defines it."""

from __future__ import annotations

from importlib import import_module
from importlib.util import find_spec
from typing import Callable

__all__ = ["lazy_attributes"]


def lazy_attributes(package: str, where: dict[str, str], names: list[str]
                    ) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of ``package``: ``name`` is imported from
    the submodule ``where[name]`` (relative to ``package``) on first use and kept in the
    package's namespace; any other name that is a submodule of ``package`` is that
    submodule, imported (as when an eager ``__init__`` had imported it along the way);
    ``names`` (its ``__all__``) are listed by ``dir``."""
    module = import_module(package)

    def getattr_(name: str):
        if name in where:
            value = getattr(import_module(f".{where[name]}", package), name)
            setattr(module, name, value)
            return value
        if not name.startswith("__") and find_spec(f"{package}.{name}") is not None:
            return import_module(f".{name}", package)  # the import binds it in the package
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted(set(vars(module)) | set(names))

    return getattr_, dir_
