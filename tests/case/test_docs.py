"""The key reference in cases/README.md is the one generated from the schema."""

from mechsim.case.docs import BEGIN, END, documented_block, key_reference
from tests.conftest import CASES


def test_cases_readme_documents_every_key_exactly():
    text = (CASES / "README.md").read_text(encoding="utf-8")
    block = documented_block(text)
    assert block is not None, f"cases/README.md lacks the markers {BEGIN!r} ... {END!r}"
    assert block == key_reference(), "cases/README.md is out of date: regenerate with `mechsim schema`"
