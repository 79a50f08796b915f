"""The meshcat scene's colours (RGB hex) and the replay's legend that names them."""

from __future__ import annotations

#: Colour of the tip marker per controller phase.
PHASE_COLORS = {"free": 0x00CCCC, "contact": 0xAA44FF, "identify": 0x22AA44, "fixed": 0x888888}
TRUE_FORCE_COLOR = 0xDD2222
ESTIMATED_FORCE_COLOR = 0xFFCC00
TRAIL_COLOR = 0xFFFFFF
PATH_COLOR = 0x000000


def _color(value: int) -> str:
    return f"#{value:06x}"


def with_legend(html: str, force_scale: float) -> str:
    """``html`` with a fixed box, top left, naming each colour of the scene (the force
    arrows with their scale, ``force_scale`` [m/N])."""
    entries = [
        (TRUE_FORCE_COLOR, f"true contact force ({1e3 * force_scale:.3g} mm/N)"),
        (ESTIMATED_FORCE_COLOR, f"estimated force ({1e3 * force_scale:.3g} mm/N)"),
        (PATH_COLOR, "desired path"),
        (TRAIL_COLOR, "tip trail"),
        *((color, f"tip: {phase} phase") for phase, color in PHASE_COLORS.items()),
    ]
    rows = "".join(
        f'<div><span style="display:inline-block;width:12px;height:12px;margin-right:6px;'
        f'background:{_color(color)};border:1px solid #666"></span>{text}</div>'
        for color, text in entries
    )
    legend = (
        '<div id="replay-legend" style="position:fixed;top:8px;left:8px;z-index:10;'
        "background:rgba(255,255,255,0.85);padding:6px 8px;font:12px sans-serif;"
        f'border-radius:4px">{rows}</div>'
    )
    head, body_end, tail = html.rpartition("</body>")
    return f"{head}{legend}{body_end}{tail}" if body_end else html + legend
