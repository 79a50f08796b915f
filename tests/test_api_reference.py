"""The API reference (docs/reference) builds from the docstrings with no warning, and
documents every name the package exports.

Sphinx runs with warnings as errors, so a docstring that breaks the reStructuredText
(an unclosed literal, an indentation docutils cannot read) fails here, not on a reader.
"""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import pytest
from sphinx.cmd.build import build_main

import adaptive_interaction as ai

# A build takes about 10 s (slow). Sphinx's own extensions use interfaces it deprecates:
# not the reference's concern.
pytestmark = [
    pytest.mark.slow,
    pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::PendingDeprecationWarning"),
]

ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = (
    "robot",
    "dynamics",
    "control",
    "control.limits",
    "estimation",
    "reference",
    "simulation",
    "scenarios",
    "live",
)


@pytest.fixture(scope="module")
def documented(tmp_path_factory: pytest.TempPathFactory) -> set[str]:
    """The names of every object the built reference describes (its anchors)."""
    out = tmp_path_factory.mktemp("reference")
    status = build_main(
        ["-W", "--keep-going", "-q", "-b", "html", str(ROOT / "docs" / "reference"), str(out)]
    )
    assert status == 0, "the API reference has warnings (run sphinx -W on docs/reference)"
    ids: set[str] = set()
    for page in out.glob("*.html"):
        ids |= set(re.findall(r'id="(adaptive_interaction\.[\w.]+)"', page.read_text()))
    return ids


def test_every_top_level_name_is_documented(documented: set[str]) -> None:
    names = {anchor.rsplit(".", 1)[1] for anchor in documented}
    modules = {"errors", "scenarios", "__version__"}  # modules and the version string
    missing = [name for name in ai.__all__ if name not in names and name not in modules]
    assert not missing, missing


@pytest.mark.parametrize("package", SUBPACKAGES)
def test_every_subpackage_export_is_documented(documented: set[str], package: str) -> None:
    module = importlib.import_module(f"adaptive_interaction.{package}")
    # Classes and functions; constants and type aliases have no docstring of their own.
    exported = [
        name
        for name in module.__all__
        if inspect.isclass(getattr(module, name)) or inspect.isfunction(getattr(module, name))
    ]
    missing = [
        name for name in exported if f"adaptive_interaction.{package}.{name}" not in documented
    ]
    assert not missing, missing
