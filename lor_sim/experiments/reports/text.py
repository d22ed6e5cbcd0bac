"""Small pieces of text every report writes the same way."""

from __future__ import annotations


def pct(value: float | None, digits: int = 1) -> str:
    """``0.4213`` -> ``"42.1 %"``; ``None`` -> ``"-"``."""
    return "-" if value is None else f"{100 * value:.{digits}f} %"


def ci_text(stat: dict, scale: float = 1.0, digits: int = 1, unit: str = "") -> str:
    """``mean [lo, hi]`` of a ``{"mean", "ci95"}`` statistic, scaled."""
    lo, hi = stat["ci95"]
    return f"{scale * stat['mean']:.{digits}f}{unit} [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]"


def and_list(items) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]
