"""mechsim: dynamics of mechatronic drive trains from YAML case files.

Public API (imports nothing heavy; click and matplotlib are never imported here):

>>> from mechsim import load_case          # doctest: +SKIP
>>> case = load_case("cases/sicomat_5m4s.yaml")  # doctest: +SKIP
"""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("mechsim")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0.0.0+unknown"

from .case import Case, load_case  # noqa: E402
from .errors import CaseError, MechsimError  # noqa: E402

__all__ = ["Case", "CaseError", "MechsimError", "load_case", "__version__"]
