"""``adaptive-interaction run``: a scenario (or your arm's table task), its figures, metrics
and log, an optional live view and replay."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .. import scenarios
from ..analysis.metrics import METRIC_UNITS, all_metrics, peak_effort_fraction
from ..errors import AdaptiveInteractionError, SimulationDiverged
from ..simulation import Log, Scenario, simulate
from .progress import progress_bar


def _simulate(
    scenario: Scenario, show_progress: bool, monitor: Any = None, out: Path | None = None
) -> Log:
    """The run, with a progress bar; a run that diverges leaves its rows in
    ``out / "log.npz"`` and says so in its error."""
    bar, update = progress_bar(scenario.name, show_progress)
    try:
        return simulate(scenario, progress=update, monitor=monitor)
    except SimulationDiverged as error:
        if out is None or error.log is None:
            raise
        error.log.save(out / "log.npz")
        raise SimulationDiverged(
            f"{error} (the {len(error.log.t)} rows before it: {out / 'log.npz'})"
        ) from error
    finally:
        bar.close()


#: A final force error [× h_d] above which the run is said not to have settled.
UNSETTLED_FORCE_ERROR = 0.05


def _settling_note(metrics: dict[str, Any]) -> str:
    """The notes a run's end deserves, one per line ("" when none applies):

    * joint stiction hides more than the set point (``final_stiction_bound`` > ``h_d``):
      the estimate cannot tell the pressed force to better than that;
    * the loop had not settled: the estimate, which the force loop (19) regulates, is off
      the set point by more than 5 % of ``h_d`` (a stiffer surface, a shorter
      ``--duration``; without the estimate in the metrics, the true force off by more than
      5 % and more than stiction can hide);
    * the estimate holds the set point but the true force is off by more than 5 % and more
      than stiction hides: what the estimate cannot see, inside its error bar or beyond;
    * the tool is not pressing at all (true force under 5 % of ``h_d``) while the estimate
      reads a force: the estimate is biased, and a longer run would not help.

    ``--duration`` is advised only where the run takes it (``--robot``: an ``arm`` entry).
    """
    error, force = metrics.get("final_force_error"), metrics.get("desired_force")
    if error is None or force is None:
        return ""
    notes = []
    stiction = metrics.get("final_stiction_bound", 0.0)
    if stiction > force:
        notes.append(
            f"note: joint stiction leaves the estimate {stiction:.3g} N uncertain, more than "
            f"the set point {force:g} N: the force it regulates can be that far from the one "
            "pressed (the URDF's Coulomb friction; a larger set point or a joint torque "
            "sensor would tell them apart)"
        )
    estimate = metrics.get("final_normal_estimate")
    pressed = metrics.get("final_normal_force")
    off = error > UNSETTLED_FORCE_ERROR and error * force > stiction
    longer = "arm" in metrics
    if (
        estimate is not None
        and pressed is not None
        and abs(pressed) < UNSETTLED_FORCE_ERROR * force < abs(estimate)
    ):
        notes.append(
            f"note: the tool is not pressing (true force {pressed:.3g} N) while the estimate "
            f"reads {estimate:.3g} N: the estimate is biased by more than the set point (a "
            "model, drive or payload error the controller does not know: see the warnings "
            "before the task, and the error bar final_error_bound); a longer run would not "
            "help"
        )
    elif estimate is not None and abs(estimate - force) > UNSETTLED_FORCE_ERROR * force:
        notes.append(_unsettled(error, abs(estimate - force) / force, longer))
    elif estimate is None and off:
        notes.append(_unsettled(error, None, longer))
    elif off:
        bound = metrics.get("final_error_bound", 0.0)
        inside = "inside" if error * force <= bound else "beyond"
        notes.append(
            f"note: the estimate holds the set point but the true force is off it by "
            f"{error:.1%} of it ({error * force:.3g} N), {inside} the estimate's error bar "
            f"({bound:.3g} N: stiction, model, drives and noise): see the warnings before "
            "the task"
        )
    return "\n".join(notes)


def _unsettled(error: float, estimate_error: float | None, longer: bool) -> str:
    estimate = "" if estimate_error is None else f", the estimate {estimate_error:.1%}"
    advice = "a longer --duration lets it settle; " if longer else ""
    return (
        f"note: the force had not settled when the run ended (final error {error:.1%} of "
        f"the set point{estimate}): {advice}a stiffer surface settles slower"
    )


def _format(value: object) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def make_output_folder(out: Path) -> None:
    """Create ``--out`` (and its parents), or refuse it naming the flag."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise AdaptiveInteractionError(f"--out: cannot create {out}: {error.strerror}") from error


def run(
    scenario: str | Scenario,
    out: Path,
    show_progress: bool = True,
    viz: bool = False,
    speed: float = 1.0,
    record: bool = False,
    plant: str | None = None,
) -> dict[str, Any]:
    """Run a scenario and its comparison variants; write figures, metrics and logs.

    ``plant`` (``"pinocchio"`` or ``"mujoco"``) overrides the scenario's engine; the
    variants run on the scenario's engine, faults and stated torque accuracy;
    ``metrics.json`` records the engine as ``"plant"``. A two-phase run (with a free
    motion) also fits its free phase offline (``offline_identification`` in
    ``metrics.json``) and writes ``identified.urdf`` (+ ``.srdf``) next to the figures.
    """
    # Imported here: matplotlib is only needed by this command.
    from ..analysis.plots import save_comparison, save_figures

    if isinstance(scenario, str):
        scenario = scenarios.get(scenario)
    if plant is not None:
        scenario = scenario.replace(plant=plant)
    make_output_folder(out)
    drawn = None
    if record:  # what the replay draws, checked before the run (a missing mesh warns here)
        from ..analysis.viz import drawable

        drawn = drawable(scenario.robot)
    log = _simulate_viewed(scenario, show_progress, speed) if viz else None
    log = _simulate(scenario, show_progress, out=out) if log is None else log
    robot = scenario.robot
    metrics = {
        "plant": scenario.physics.plant,
        "arm": {
            "name": robot.name,
            "tip_frame": robot.tip_frame,
            "locked_joints": robot.locked_joints,
        },
        **all_metrics(log, scenario),
    }
    locked = {name: v[0] if len(v) == 1 else v for name, v in robot.locked_joints.items()}
    print(f"{robot.name}: tip frame {robot.tip_frame!r}, locked joints {locked}")
    log.save(out / "log.npz")
    figures = save_figures(log, scenario, out)
    comparison = _comparison_runs(log, scenario, metrics, show_progress)
    if comparison is not None:
        figures.append(save_comparison(comparison, out / "comparison_normal_force.png"))
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    _print_metrics(scenario, metrics, log)
    print(f"wrote {out / 'metrics.json'}, {out / 'log.npz'} and {len(figures)} figures in {out}")
    if scenario.identification.free_motion is not None:  # two phases: the identified model
        try:
            metrics["offline_identification"] = _identified_model(log, scenario, out)
        except AdaptiveInteractionError as error:  # e.g. too short a motion to fit
            print(f"no identified.urdf: {error}")
        else:
            (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if record:  # last: the results are on disk before anything optional can fail
        from ..analysis.viz import record as record_replay

        print(f"wrote {record_replay(log, scenario, out / 'replay.html', robot=drawn)}")
    return metrics


def _print_metrics(scenario: Scenario, metrics: dict[str, Any], log: Log) -> None:
    """The run's metrics, a line each with its unit, its variants' forces, and the notes."""
    print(f"{scenario.name}: {scenario.description}")
    for key, value in metrics.items():
        if key != "variants":
            print(f"  {key:33s} {_format(value)} {METRIC_UNITS.get(key, '')}".rstrip())
    for label, values in metrics.get("variants", {}).items():
        print(
            f"  [{label}] final normal force {values['final_normal_force']:.4g} N, "
            f"estimate {values['final_normal_estimate']:.4g} N"
        )
    for note in (_settling_note(metrics), _effort_note(log, scenario)):
        if note:
            print(note)


def _comparison_runs(
    log: Log, scenario: Scenario, metrics: dict[str, Any], show_progress: bool
) -> dict[str, tuple[Log, Scenario]] | None:
    """The scenario's comparison runs beside this one (``None`` without any), their
    metrics added under ``metrics["variants"]``. They face what this run faced: its
    engine, drives and stated accuracy."""
    conditions = {
        "plant": scenario.physics.plant,
        "faults": scenario.faults,
        "torque_accuracy": scenario.estimation.torque_accuracy,
    }
    variants = {label: v.replace(**conditions) for label, v in scenarios.variants(scenario).items()}
    if not variants:
        return None
    runs = {"this run": (log, scenario)}
    metrics["variants"] = {}
    for label, variant in variants.items():
        variant_log = _simulate(variant, show_progress)
        runs[label] = (variant_log, variant)
        metrics["variants"][label] = {
            "plant": variant.physics.plant,
            **all_metrics(variant_log, variant),
        }
    return runs


def _effort_note(log: Log, scenario: Scenario) -> str:
    """A note when a joint was commanded more than its URDF effort limit ("" otherwise)."""
    share, joint = peak_effort_fraction(log, scenario)
    if share <= 1.0:
        return ""
    limit = scenario.robot.model.effortLimit[scenario.robot.joint_names.index(joint)]
    return (
        f"note: joint {joint!r} was commanded {share:.3g} times its URDF effort limit "
        f"({limit:.3g}): a real drive saturates there (the simulation delivered the torque)"
    )


def _simulate_viewed(scenario: Scenario, show_progress: bool, speed: float) -> Log:
    """The run streamed to a meshcat viewer at ``speed`` times real time (its URL printed)."""
    from ..analysis.viz import SceneView, live_monitor

    view = SceneView(scenario.robot, scenario)
    print(f"meshcat viewer: {view.url}  (streaming at {speed:g}× real time)", flush=True)
    try:
        return _simulate(scenario, show_progress, live_monitor(view, speed))
    finally:
        view.close()


def _identified_model(log: Log, scenario: Scenario, out: Path) -> dict[str, Any]:
    """Fit the free phase offline, write ``identified.urdf``; the online/offline numbers."""
    from ..analysis.identification import offline_identification, write_identified_urdf

    fit = offline_identification(log, scenario)
    numbers = fit[1]
    path, which = write_identified_urdf(log, scenario, out / "identified.urdf", fit)
    print(
        f"  held-out torque error: initial {numbers['initial_torque_error']:.4g} N m|N, online "
        f"{numbers['online_torque_error']:.4g}, offline {numbers['offline_torque_error']:.4g}"
    )
    print(f"wrote {path} (the {which} estimate) and {path.with_suffix('.srdf').name}")
    return {**numbers, "urdf": str(path), "urdf_estimate": which}
