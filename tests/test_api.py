"""The Python API: its doctests run, its results are typed, and `import mechsim` stays cheap."""

import doctest
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import mechsim

def documented_modules() -> list[str]:
    """Every mechsim module whose docstrings hold an example (found in the source, not listed)."""
    root = Path(mechsim.__file__).resolve().parent
    found = []
    for path in sorted(root.rglob("*.py")):
        if ">>> " in path.read_text(encoding="utf-8"):
            parts = path.relative_to(root.parent).with_suffix("").parts
            found.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return found


def test_the_api_modules_have_examples():
    assert {"mechsim", "mechsim.api", "mechsim.models.system", "mechsim.models.elements", "mechsim.control.cascade"} <= set(
        documented_modules())


@pytest.mark.parametrize("module", documented_modules())
def test_doctests_run(module):
    """Every example runs and prints what it says; none is skipped."""
    imported = importlib.import_module(module)
    finder = doctest.DocTestFinder()
    skipped = [t.name for t in finder.find(imported) for e in t.examples if e.options.get(doctest.SKIP)]
    assert skipped == [], f"examples marked +SKIP in {module}: {skipped}"
    result = doctest.testmod(imported, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_every_public_name_resolves():
    for name in mechsim.__all__:
        assert getattr(mechsim, name) is not None, name
    with pytest.raises(AttributeError):
        mechsim.no_such_thing  # noqa: B018


def test_import_mechsim_is_cheap():
    """`import mechsim` imports no numpy, click or matplotlib (those come with the first use)."""
    code = "import sys, mechsim; print(sorted(m for m in ('numpy', 'click', 'matplotlib', 'scipy') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_case_result_is_typed(tmp_path):
    from tests.conftest import CASES

    result = mechsim.run_case(CASES / "sicomat_2ms.yaml")
    assert result.modal is result.results["modal"]
    assert result.simulate is None and result.compare is None
    first = result.modal.first_flexible()
    assert first.frequency_hz > 0
