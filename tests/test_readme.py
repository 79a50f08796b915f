"""The Python blocks of README.md and docs/*.md run as written (examples are smoke-tested).

Every ```` ```python ```` block of those files is a test case, ``<file>-<n>`` (n counts the
file's Python blocks from 1), so a block moved from the README into a chapter stays tested.
A case runs, in one namespace and in a temporary working directory:

1. the blocks of the file named by a ``<!-- doctest: continues FILE -->`` comment (a path
   relative to the file, as in a link), if it has one: docs/api.md continues the README's
   API example with ``<!-- doctest: continues ../README.md -->``;
2. the file's earlier blocks, in order;
3. the block itself.

The namespace's ``__name__`` is not ``"__main__"``, so a block's
``if __name__ == "__main__":`` part (a 4-minute campaign) is compiled but not run. A block
that cannot run in a test (the meshcat sketch, with its ``for ...:`` loop placeholder)
follows a ``<!-- doctest: skip (reason) -->`` line and is reported as skipped, with the
reason.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOC_FILES = (README, *sorted((ROOT / "docs").glob("*.md")))

SKIP = re.compile(r"^<!-- doctest: skip \((?P<reason>[^)]+)\) -->$")
CONTINUES = re.compile(r"^<!-- doctest: continues (?P<file>\S+) -->$", flags=re.M)


@dataclass(frozen=True)
class Block:
    path: Path
    number: int  # 1-based among the file's Python blocks
    line: int  # 1-based line of the opening fence
    code: str
    skip: str | None  # the reason, for an illustrative block

    @property
    def name(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def python_blocks(path: Path) -> list[Block]:
    lines = path.read_text().splitlines()
    blocks, index = [], 0
    while index < len(lines):
        if lines[index].strip() == "```python":
            end = next(j for j in range(index + 1, len(lines)) if lines[j].strip() == "```")
            previous = next((lines[j] for j in range(index - 1, -1, -1) if lines[j].strip()), "")
            skip = SKIP.match(previous.strip())
            code = "\n".join(lines[index + 1 : end]) + "\n"
            blocks.append(
                Block(path, len(blocks) + 1, index + 1, code, skip["reason"] if skip else None)
            )
            index = end
        index += 1
    return blocks


def prelude(path: Path, seen: tuple[Path, ...] = ()) -> list[Block]:
    """The runnable blocks of the files ``path`` continues (recursively)."""
    blocks: list[Block] = []
    for match in CONTINUES.finditer(path.read_text()):
        other = (path.parent / match["file"]).resolve()
        assert other.is_file(), f"{path.name}: continues {match['file']}, which does not exist"
        assert other not in seen, f"{path.name}: circular 'continues'"
        blocks += prelude(other, (*seen, path)) + [b for b in python_blocks(other) if not b.skip]
    return blocks


def run_through(block: Block, namespace: dict[str, object]) -> dict[str, object]:
    """Run ``block`` after what it depends on (see the module docstring)."""
    earlier = [b for b in python_blocks(block.path)[: block.number - 1] if not b.skip]
    for step in (*prelude(block.path), *earlier, block):
        exec(compile(step.code, step.name, "exec"), namespace)
    return namespace


def find_block(text: str) -> Block:
    """The one documented block containing ``text``, wherever it lives now."""
    found = [b for path in DOC_FILES for b in python_blocks(path) if text in b.code]
    assert len(found) == 1, f"{len(found)} documented Python blocks contain {text!r}"
    return found[0]


CASES = [block for path in DOC_FILES for block in python_blocks(path)]


def test_blocks_found():
    """The parser sees the README's API example (a fence change would silently drop it)."""
    assert any("ai.load_robot" in b.code for b in python_blocks(README))


@pytest.mark.parametrize(
    "block", CASES, ids=[f"{b.path.relative_to(ROOT)}-{b.number}" for b in CASES]
)
def test_block_runs(block: Block, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    if block.skip:
        pytest.skip(block.skip)
    monkeypatch.chdir(tmp_path)  # blocks may write files (the API example saves run.npz)
    run_through(block, {"__name__": "docs"})


def test_api_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    block = find_block("ai.load_robot")
    assert block.path == README, "the API example belongs in the README"
    monkeypatch.chdir(tmp_path)  # the example saves run.npz
    namespace = run_through(block, {"__name__": "docs"})
    assert (tmp_path / "run.npz").is_file()
    tau = namespace["tau"]
    assert getattr(tau, "shape", None) == (2,)


def test_options_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """The options block, run after the API block (its `__main__` campaign is skipped:
    the namespace's ``__name__`` is not ``"__main__"``)."""
    block = find_block("parametrization=")
    monkeypatch.chdir(tmp_path)
    namespace = run_through(block, {"__name__": "docs"})
    ctrl = namespace["ctrl"]
    assert getattr(ctrl, "parametrization", None) == "log-cholesky"
    assert "result" not in namespace
