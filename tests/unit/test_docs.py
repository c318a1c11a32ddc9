"""The shipped reference docs/project-files.md is the one the declarations generate."""

from pathlib import Path

from chipsim.docs import reference
from chipsim.parameters import PARAMS


def test_reference_is_up_to_date():
    shipped = Path("docs/project-files.md").read_text()
    assert shipped == reference(), "run `chipsim docs` to regenerate docs/project-files.md"


def test_every_key_documented():
    text = reference()
    for p in PARAMS:
        assert f"`{p.key}`" in text
