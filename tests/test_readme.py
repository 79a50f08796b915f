"""The README's Python example runs as written (examples are smoke-tested)."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_api_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    example = next(block for block in blocks if "ai.load_robot" in block)
    monkeypatch.chdir(tmp_path)  # the example saves run.npz
    namespace: dict[str, object] = {}
    exec(compile(example, "README.md", "exec"), namespace)
    assert (tmp_path / "run.npz").is_file()
    tau = namespace["tau"]
    assert getattr(tau, "shape", None) == (2,)


def test_options_example_runs(tmp_path, monkeypatch):
    """The options block, run after the API block (its `__main__` campaign is skipped:
    the namespace's ``__name__`` is not ``"__main__"``)."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    example = next(block for block in blocks if "ai.load_robot" in block)
    options = next(block for block in blocks if "parametrization=" in block)
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "readme"}
    exec(compile(example, "README.md", "exec"), namespace)
    exec(compile(options, "README.md", "exec"), namespace)
    ctrl = namespace["ctrl"]
    assert getattr(ctrl, "parametrization", None) == "log-cholesky"
    assert "result" not in namespace
