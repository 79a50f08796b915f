"""Analysis of runs: nothing below this layer imports it.

Parts:
    metrics: the numbers behind Figs. 2–5 and the sliding phase.
    identification_metrics: how well a free phase identified the plant (held-out torque).
    surface_metrics: force, normal estimate and path against the true (unknown) surface.
    plots: Figs. 2–5 and the comparison figures (matplotlib).
    comparison: the adaptive estimate against the momentum observer.
    variant: one campaign run: a randomised variant of a scenario, run and scored.
    sweep: robustness campaigns over any ``concurrent.futures`` executor (Dask too).
    viz: meshcat, live and as an offline replay (imported on demand: it needs meshcat).
    scene_view: :class:`SceneView`, the scene those draw into.
    drawable: what the replay draws of a robot (its visuals, or a stick figure).
    scene_geometry: where the replay draws the arrows, the surface and the camera.
"""
