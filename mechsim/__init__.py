"""mechsim: dynamics of mechatronic drive trains from YAML case files.

Public API (imports nothing heavy; click and matplotlib are never imported here):

>>> from mechsim import load_case          # doctest: +SKIP
>>> case = load_case("cases/sicomat_5m4s.yaml")  # doctest: +SKIP
"""

from .case import Case, load_case
from .errors import CaseError, MechsimError


def __getattr__(name: str):
    # the version is looked up on first use: importlib.metadata (with the email package it
    # parses metadata with) costs ~40 ms of every command's start-up otherwise
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("mechsim")
        except PackageNotFoundError:  # running from a source tree that was not installed
            value = "0.0.0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module 'mechsim' has no attribute {name!r}")

__all__ = ["Case", "CaseError", "MechsimError", "load_case", "__version__"]
