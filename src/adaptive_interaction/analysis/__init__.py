"""Analysis of runs: nothing below this layer imports it.

Parts:
    metrics: the numbers behind Figs. 2–5, the identification and the sliding phase.
    surface_metrics: force, normal estimate and path against the true (unknown) surface.
    plots: Figs. 2–5 and the comparison figures (matplotlib).
    comparison: the adaptive estimate against the momentum observer.
    sweep: robustness campaigns over any ``concurrent.futures`` executor (Dask too).
    viz: meshcat, live and as an offline replay (imported on demand: it needs meshcat).
"""
