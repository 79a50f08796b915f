"""Deliberate bugs, planted one at a time in a copy of ``src/``, each run
against the test named to kill it (``python mutation/named.py``; not part of CI)."""

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

WT = Path(__file__).resolve().parents[1]
M = [
    (
        "for_force on 50%→30%",
        "control/contact_detection.py",
        '"on_force": 0.5 * desired_force',
        '"on_force": 0.3 * desired_force',
        "tests/test_contact_detection.py::test_for_force_defaults_are_50_and_20_percent_and_50_ms",
    ),
    (
        "for_force off 20%→45%",
        "control/contact_detection.py",
        '"off_force": 0.2 * desired_force',
        '"off_force": 0.45 * desired_force',
        "tests/test_contact_detection.py::test_for_force_defaults_are_50_and_20_percent_and_50_ms",
    ),
    (
        "for_force dwell 50→5 ms",
        "control/contact_detection.py",
        '"dwell_time": 0.05',
        '"dwell_time": 0.005',
        "tests/test_contact_detection.py::test_for_force_defaults_are_50_and_20_percent_and_50_ms",
    ),
    (
        "ball projection → zero",
        "control/safeguards.py",
        "wrench[rows] = part * (bound / norm)",
        "wrench[rows] = 0.0",
        "tests/test_safeguards.py::test_ball_projection_keeps_the_direction_and_sets_the_norm",
    ),
    (
        "ball projection → clip per component",
        "control/safeguards.py",
        "wrench[rows] = part * (bound / norm)",
        "wrench[rows] = np.clip(part, -bound, bound)",
        "tests/test_safeguards.py::test_ball_projection_keeps_the_direction_and_sets_the_norm",
    ),
    (
        "leakage toward 0",
        "control/safeguards.py",
        "np.subtract(current, reference, out=buffer)",
        "np.subtract(current, 0.0, out=buffer)",
        "tests/test_safeguards.py::test_leakage_decays_toward_the_initial_wrench_not_zero",
    ),
    (
        "physical_violations ignores tolerance",
        "dynamics/physical.py",
        "if not margins[b] > tolerance",
        "if not margins[b] > 0.0",
        "tests/test_physical.py::test_physical_violations_reports_exactly_the_bodies_within_the_tolerance",
    ),
    (
        "trust region removed",
        "control/laws.py",
        "if largest > LOG_CHOLESKY_TRUST:",
        "if False:",
        "tests/test_physical.py::test_log_cholesky_trust_region_bounds_each_coordinate_step",
    ),
    (
        "final_estimate_error → |mean − h_d|",
        "analysis/metrics.py",
        '"final_estimate_error": float(np.max(np.abs(h_hat_n[final] - desired)) / scale)',
        '"final_estimate_error": float(abs(np.mean(h_hat_n[final]) - desired) / scale)',
        "tests/test_metrics.py::test_contact_metrics_have_their_worked_out_values",
    ),
    (
        "sweep variant drops its model error",
        "analysis/sweep.py",
        "initial[: regressor.n_inertial] *= np.repeat(scale, 10)",
        "pass",
        "tests/test_robustness.py::test_apply_variant_applies_every_perturbation",
    ),
    (
        "force loop lower bound removed",
        "control/force_loop.py",
        "if shift > self.max_shift or shift < -self.max_shift:\n"
        "            shift = max(-self.max_shift, min(self.max_shift, shift))",
        "if shift > self.max_shift:\n            shift = min(self.max_shift, shift)",
        "tests/test_force_loop.py::test_both_bounds_hold_and_stop_the_integrator",
    ),
    (
        "sign of δẍ flipped",
        "control/force_loop.py",
        "acceleration = -self.gain * force_rate",
        "acceleration = self.gain * force_rate",
        "tests/test_force_loop.py::test_acceleration_is_minus_gain_times_the_force_rate",
    ),
]
for label, rel, old, new, test in M:
    box = Path(tempfile.mkdtemp(prefix="named-mutant-"))
    shutil.copytree(WT / "src", box / "src")
    f = box / "src/adaptive_interaction" / rel
    s = f.read_text()
    assert s.count(old) == 1, (label, s.count(old))
    f.write_text(s.replace(old, new))
    r = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-x", test],
        cwd=WT,
        env={**os.environ, "PYTHONPATH": str(box / "src")},
        capture_output=True,
        text=True,
    )
    shutil.rmtree(box)
    last = (r.stdout.strip().splitlines() or ["?"])[-1]
    print(
        f"{'KILLED' if r.returncode == 1 else f'NOT KILLED rc={r.returncode}':10s} "
        f"{label:40s} {test.split('::')[1]} | {last}",
        flush=True,
    )
