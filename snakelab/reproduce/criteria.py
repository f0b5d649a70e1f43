"""Drawing what a verdict compares on a result's figure.

Every figure of ``snakelab reproduce`` marks the criterion its verdict applies: a pass band
about the theory (R1, R2), a threshold line (R3, R4, R6, R8, R10), a bound on a ratio (R5, R7a,
R7b), the required end points of a staircase (R9). Each mark is drawn from the same module
constant that the verdict reads, never from a second copy of the number, and its label starts
with :data:`PREFIX`, so the legend names it and :func:`criterion_artists` finds it.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

#: How the label of every artist that marks a criterion begins.
PREFIX = "criterion: "


def number(x: float) -> str:
    """``x`` as the report's texts write it: ``1e-06`` → ``1e-6``, ``0.188`` → ``0.188``."""
    text = f"{x:g}"
    mantissa, e, exponent = text.partition("e")
    if not e:
        return text
    sign = "-" if exponent.startswith("-") else ""
    return f"{mantissa}e{sign}{exponent.lstrip('+-').lstrip('0') or '0'}"


def label(text: str) -> str:
    """The legend label of a criterion mark: ``"criterion: " + text``."""
    return PREFIX + text


def hline(ax, y: float, text: str, *, xmin: float | None = None, xmax: float | None = None,
          **style):
    """A horizontal criterion line at ``y`` labelled ``criterion: text``.

    Across the whole axes, or from ``xmin`` to ``xmax`` in data coordinates.
    """
    style = {"color": "k", "ls": "--", "lw": 1.0, **style}
    if xmin is None and xmax is None:
        return ax.axhline(y, label=label(text), **style)
    return ax.hlines(y, xmin, xmax, label=label(text), **style)


def vline(ax, x: float, text: str, **style):
    """A vertical criterion line at ``x`` labelled ``criterion: text``."""
    style = {"color": "k", "ls": "--", "lw": 1.0, **style}
    return ax.axvline(x, label=label(text), **style)


def band(ax, x, lo, hi, text: str, **style):
    """A grey pass band between ``lo`` and ``hi`` over ``x``, labelled ``criterion: text``."""
    style = {"color": "0.85", "zorder": 0, "lw": 0, **style}
    return ax.fill_between(x, lo, hi, label=label(text), **style)


def ratio_panel(ax, groups: Mapping[str, tuple[Sequence[float], Sequence[float]]],
                bounds: Mapping[str, float | None], bound_text: str) -> None:
    """Peak-torque ratios per switch time, CPG against sinusoid, and what their worst must meet.

    The torque-at-transitions criteria (R7a, R7b): in every group (a transition) the CPG's
    worst ratio must lie below the sinusoid's worst (a dashed red line per group), and below
    ``bounds[name]`` where that is not None (one black line, labelled ``bound_text``).

    Args:
        ax: the axes.
        groups: ``{name: (CPG ratios, sinusoid ratios)}``, one ratio per switch time.
        bounds: ``{name: bound or None}``.
        bound_text: the label of the bound, after ``"criterion: "``.
    """
    width = 0.8
    ticks = []
    for g, (name, (cpg, sin)) in enumerate(groups.items()):
        n = max(len(cpg), 1)
        x = g + (np.arange(len(cpg)) + 0.5) / n * width - width / 2
        ax.plot(x, sin, "s", color="tab:red", mfc="none",
                label="sinusoid, per switch time" if g == 0 else None)
        ax.plot(x, cpg, "o", color="tab:blue",
                label="CPG, per switch time" if g == 0 else None)
        ax.hlines(max(sin), g - width / 2, g + width / 2, color="tab:red", ls="--", lw=1.0,
                  label=label("CPG's worst < the sinusoid's worst") if g == 0 else None)
        bound = bounds.get(name)
        if bound is not None:
            first = not any(b is not None for b in list(bounds.values())[:g])
            ax.hlines(bound, g - width / 2, g + width / 2, color="k", ls="-", lw=1.2,
                      label=label(bound_text) if first else None)
        ticks.append(name)
    ax.set_xticks(range(len(ticks)), ticks, fontsize=8)
    ax.set_xlim(-0.6, len(ticks) - 0.4)
    top = max([max(max(c), max(r)) for c, r in groups.values()]
              + [b for b in bounds.values() if b is not None])
    ax.set_ylim(0, 1.7 * top)              # room for the legend above the markers
    ax.set_ylabel("peak ratio (after ÷ steady)")
    ax.legend(fontsize=7, loc="upper left")


def criterion_artists(fig) -> list:
    """Every artist of ``fig`` whose label starts with :data:`PREFIX` (lines, bands, markers)."""
    found = []
    for ax in fig.axes:
        for artist in ax.get_children():
            text = artist.get_label() if hasattr(artist, "get_label") else ""
            if isinstance(text, str) and text.startswith(PREFIX):
                found.append(artist)
    return found


def legend_labels(fig) -> list[str]:
    """The texts of every legend of ``fig``."""
    out = []
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None:
            out += [t.get_text() for t in leg.get_texts()]
    for leg in getattr(fig, "legends", []):
        out += [t.get_text() for t in leg.get_texts()]
    return out
