"""The README and docs/*.md hang together: links resolve, every chapter is reachable from
the README, the commands they show name real files and scenarios, and the README's test
command is the one CI runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import adaptive_interaction as ai

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CHAPTERS = sorted((ROOT / "docs").glob("*.md"))
DOC_FILES = (README, *CHAPTERS)
IDS = [str(p.relative_to(ROOT)) for p in DOC_FILES]

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", flags=re.S | re.M)


def prose(path: Path) -> str:
    """The file without its fenced code blocks."""
    return FENCE.sub("", path.read_text())


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    return {slug(m[1]) for m in re.finditer(r"^#+ (.*)$", prose(path), flags=re.M)}


@pytest.mark.parametrize("path", DOC_FILES, ids=IDS)
def test_relative_links_resolve(path: Path):
    broken = []
    for target in LINK.findall(prose(path)):
        if re.match(r"[a-z]+:", target):  # http(s), mailto: not checked offline
            continue
        file, _, anchor = target.partition("#")
        resolved = (path.parent / file).resolve() if file else path
        checks_anchor = bool(anchor) and resolved.suffix == ".md"
        if not resolved.exists() or (checks_anchor and anchor not in anchors(resolved)):
            broken.append(target)
    assert not broken, f"{path.name}: broken links {broken}"


def test_every_chapter_is_linked_from_the_readme():
    linked = {(ROOT / t.partition("#")[0]).resolve() for t in LINK.findall(prose(README))}
    missing = [p.name for p in CHAPTERS if p.resolve() not in linked]
    assert not missing, f"chapters not linked from README.md: {missing}"


def test_readme_stays_a_readme():
    assert len(README.read_text().splitlines()) < 250


@pytest.mark.parametrize("path", DOC_FILES, ids=IDS)
def test_shown_scripts_exist(path: Path):
    shown = re.findall(
        r"python3? ((?:examples|docs/scripts|benchmarks)/[\w/]+\.py)", path.read_text()
    )
    missing = [script for script in shown if not (ROOT / script).is_file()]
    assert not missing, f"{path.name} shows scripts that do not exist: {missing}"


@pytest.mark.parametrize("path", DOC_FILES, ids=IDS)
def test_shown_scenarios_exist(path: Path):
    shown = re.findall(r"adaptive-interaction (?:run|sweep) ([a-z0-9][a-z0-9-]*)", path.read_text())
    unknown = sorted(set(shown) - set(ai.scenarios.names()))
    assert not unknown, f"{path.name} runs unregistered scenarios: {unknown}"


def test_readme_test_command_is_what_ci_runs():
    """The quick start's second command installs the test extra and runs pytest, as CI does."""
    commands = re.findall(r"^```bash\n(.*?)```", README.read_text(), flags=re.S | re.M)
    test_command = next(c for c in commands if '".[test]"' in c)
    assert 'pip install ".[test]"' in test_command
    assert "python -m pytest" in test_command
    ci = (ROOT / ".ci" / "run").read_text()
    assert 'pip install --quiet ".[test]"' in ci
    assert re.search(r"^python -m pytest\b", ci, flags=re.M)


# ------------------------------------------------------------------ quoted numbers
#: Numbers the README and the chapters quote, with how to measure them: (file, the text
#: that quotes it, the number, run, metric of all_metrics, factor to the quoted unit). The
#: measured value must round to the quoted number (half a unit of its last digit). The runs
#: are deterministic, so this is exact, not statistical.
QUOTED = [
    (
        "README.md",
        "within 0.16 % of the 0.8 N set point",
        "0.16",
        "paper",
        "final_force_error",
        100,
    ),
    (
        "README.md",
        "its sensorless estimate within 0.10 %",
        "0.10",
        "paper",
        "final_estimate_error",
        100,
    ),
    ("docs/results.md", "| < 1 % | 0.16 % |", "0.16", "paper", "final_force_error", 100),
    ("docs/results.md", "| < 1 % | 0.10 % |", "0.10", "paper", "final_estimate_error", 100),
    (
        "docs/results.md",
        "| < 0.008 N | 0.00054 N |",
        "0.00054",
        "paper",
        "final_tangential_estimate",
        1,
    ),
    ("docs/results.md", "| < 1e-4 rad | 1.8e-6 rad |", "1.8e-6", "paper", "final_joint_error", 1),
    ("docs/results.md", "| < 5 % | 0.04 % |", "0.04", "paper", "penetration_error", 100),
    (
        "docs/results.md",
        "| < 1e-4 m | 7.5e-5 m |",
        "7.5e-5",
        "paper",
        "task_tangential_path_error",
        1,
    ),
    (
        "docs/results.md",
        "the estimate stays within 3.2 %",
        "3.2",
        "paper-noise",
        "final_estimate_error",
        100,
    ),
    (
        "docs/results.md",
        "the true force stays within 1.0 %",
        "1.0",
        "paper-noise",
        "final_force_error",
        100,
    ),
    (
        "docs/results.md",
        "With ten times that noise, the estimate's error grows to 31 %",
        "31",
        "paper-noise-10x",
        "final_estimate_error",
        100,
    ),
]

NUMBER = re.compile(r"\d+(?:\.(\d+))?(?:e(-?\d+))?")


@pytest.fixture(scope="module")
def quoted_runs() -> dict[str, dict[str, float]]:
    from adaptive_interaction.analysis.metrics import all_metrics

    paper = ai.scenarios.get("paper")
    scenarios = {
        "paper": paper,
        "paper-noise": paper.replace(encoder_resolution=1e-5, velocity_noise=1e-3, seed=1),
        "paper-noise-10x": paper.replace(encoder_resolution=1e-4, velocity_noise=1e-2, seed=1),
    }
    return {name: all_metrics(ai.simulate(s), s) for name, s in scenarios.items()}


@pytest.mark.parametrize(("doc", "text", "number", "run", "key", "factor"), QUOTED)
def test_quoted_numbers_are_what_the_runs_give(quoted_runs, doc, text, number, run, key, factor):
    assert text in (ROOT / doc).read_text(), f"{doc} no longer says {text!r}"
    assert number in text
    match = NUMBER.fullmatch(number)
    assert match is not None
    quoted = float(number)
    decimals = len(match[1] or "") - int(match[2] or 0)
    measured = quoted_runs[run][key] * factor
    assert abs(measured - quoted) <= 0.5 * 10.0**-decimals * (1 + 1e-9), (doc, text, measured)


@pytest.mark.slow
def test_the_sensor_noise_spread_over_seeds_is_what_results_md_quotes():
    """results.md quotes the spread of the noisy paper runs over seeds 1–8, rounded: the
    smallest and largest estimate and force errors at both noise levels must round to it
    (to the quoted digits: half a unit of the last one)."""
    from adaptive_interaction.analysis.metrics import all_metrics

    paper = ai.scenarios.get("paper")
    levels = {
        "first": {"encoder_resolution": 1e-5, "velocity_noise": 1e-3},
        "tenfold": {"encoder_resolution": 1e-4, "velocity_noise": 1e-2},
    }
    quoted = {  # (estimate min, max), (force min, max) [%], and each one's half unit
        "first": (((2.0, 3.6), 0.05), ((0.8, 1.4), 0.05)),
        "tenfold": (((19, 37), 0.5), ((8.5, 15), (0.05, 0.5))),
    }
    text = (ROOT / "docs" / "results.md").read_text()
    assert "2.0–3.6 % (force 0.8–1.4 %)" in text and "19–37 % (force 8.5–15 %)" in text
    for level, options in levels.items():
        runs = [paper.replace(seed=seed, **options) for seed in range(1, 9)]
        metrics = [all_metrics(ai.simulate(s), s) for s in runs]
        for key, ((low, high), half) in zip(
            ("final_estimate_error", "final_force_error"), quoted[level], strict=True
        ):
            values = [100 * m[key] for m in metrics]
            half_low, half_high = half if isinstance(half, tuple) else (half, half)
            assert abs(min(values) - low) <= half_low, (level, key, min(values))
            assert abs(max(values) - high) <= half_high, (level, key, max(values))


@pytest.mark.slow
def test_the_metrics_table_is_the_metrics_module():
    """docs/api.md's metrics table lists every metric with the unit and meaning
    ``METRIC_UNITS`` and ``METRIC_MEANINGS`` give (the estimate/estimation pair was
    defined only in a docstring), and every metric ``all_metrics`` returns has a row (run
    on a curved-surface scenario and a two-phase one, shortened)."""
    from adaptive_interaction.analysis.metrics import METRIC_MEANINGS, METRIC_UNITS

    assert set(METRIC_MEANINGS) == set(METRIC_UNITS)
    from adaptive_interaction.analysis.metrics import all_metrics

    for name, duration in (("panda-sphere", 0.5), ("paper-adaptive", 0.2)):
        scenario = ai.scenarios.get(name).replace(task_duration=duration)
        returned = set(all_metrics(ai.simulate(scenario), scenario)) - {"scenario", "robot"}
        assert returned <= set(METRIC_UNITS), (name, returned - set(METRIC_UNITS))
    text = (ROOT / "docs" / "api.md").read_text()
    for key, unit in METRIC_UNITS.items():  # (a "|" in a cell is escaped, else a new cell)
        unit, meaning = unit.replace("|", "\\|"), METRIC_MEANINGS[key].replace("|", "\\|")
        assert f"| `{key}` | {unit} | {meaning} |" in text, key


def test_the_layout_names_every_module():
    """docs/api.md's layout names every module of the package ."""
    text = (ROOT / "docs" / "api.md").read_text()
    layout = text[text.index("## Layout") :]
    package = ROOT / "src" / "adaptive_interaction"
    for path in package.rglob("*.py"):
        if path.name in ("__init__.py", "__main__.py"):
            continue
        assert re.search(rf"\b{path.stem}\b", layout), path.relative_to(package)
