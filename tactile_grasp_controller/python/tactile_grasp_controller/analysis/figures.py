"""The paper's Fig. 4 for one recorded grasp, and a comparison of many.

Every figure function returns a matplotlib Figure (shown by a notebook as it is); `save`
writes one and closes it, which is what `tactile-grasp analyze` does.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ElementTree
from itertools import cycle
from pathlib import Path

import matplotlib

if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")  # files only; a notebook keeps its inline backend
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from tactile_grasp_controller.analysis.grasp_metrics import GraspEvents, goal_segments
from tactile_grasp_controller.analysis.recording import Grasp

COLORS = plt.get_cmap("tab10").colors
LINESTYLES = ("-", "--", "-.", ":")
MAX_POINTS = 4000  # per trace in the comparison figure
LABEL_SPACING = 0.025  # of the time axis: closer events share one label
# How each kind of joint is plotted: (scale from m or rad, unit)
UNITS = {"prismatic": (1e3, "mm"), "revolute": (180 / np.pi, "deg"), None: (1.0, "m or rad")}


def joint_kinds_from_urdf(path: Path) -> dict[str, str]:
    """{joint: prismatic or revolute} of a URDF (continuous counts as revolute)."""
    kinds = {}
    for joint in ElementTree.parse(path).getroot().iter("joint"):
        kind = joint.get("type")
        kinds[joint.get("name")] = "revolute" if kind == "continuous" else kind
    return kinds


def event_lines(ax, e: GraspEvents) -> None:
    """A dashed line at each event; events closer than LABEL_SPACING of the axis share one
    label, so that labels a few ms apart do not print over each other."""
    marks = [
        (t, f"contact {i + 1}")
        for i, t in enumerate(sorted(t for t in e.first_contact if t is not None))
    ]
    marks += [(e.force_closure, "force closure"), (e.target_reached, "target"), (e.end, "end")]
    marks = sorted((t, label) for t, label in marks if t is not None)
    spacing = LABEL_SPACING * max(e.end, 1e-3)
    clusters: list[list[tuple[float, str]]] = []
    for t, label in marks:
        if clusters and t - clusters[-1][0][0] < spacing:
            clusters[-1].append((t, label))
        else:
            clusters.append([(t, label)])
    for group in clusters:
        for t, _ in group:
            ax.axvline(t, color="0.4", ls="--", lw=0.8)
        ax.text(
            group[0][0],
            1.0,
            " " + " / ".join(label for _, label in group),
            transform=ax.get_xaxis_transform(),
            fontsize=7,
            va="top",
            rotation=90,
            color="0.3",
        )


def figure_grasp(
    grasp: Grasp,
    e: GraspEvents,
    threshold: float,
    goal: float | None = None,
    title: str | None = None,
    joint_kinds: dict[str, str] | None = None,
) -> Figure:
    """Forces with f_goal and f_theta; commanded and actual joint positions; event lines."""
    title = title or f"{grasp.bag.name}, grasp {grasp.index} ({grasp.controller}, {grasp.status})"
    return figure_grasps([(grasp, e, None)], threshold, goal, title, joint_kinds)


def _goal_line(ax, grasp: Grasp, goal: float | None) -> None:
    segments = goal_segments(grasp, goal)
    if not segments:
        return
    values = sorted({round(float(v), 6) for s in segments for v in s.goals})
    label = "f_goal " + ", ".join(f"{v:g}" for v in values) + " N"
    for s, _ in enumerate(grasp.sensors):
        t = [x for seg in segments for x in (seg.start, seg.end)]
        f = [seg.goals[s] for seg in segments for _ in (0, 1)]
        ax.plot(t, f, color="k", lw=0.8, label=label if s == 0 else None)


def _joint_axes(bottom, grasp: Grasp, joint_kinds):
    """The axis each controlled joint is drawn on, in its unit: prismatic and unknown joints
    on the left axis, revolute ones on a right axis when both kinds are present."""
    kinds = [(joint_kinds or {}).get(j) for j in grasp.joints]
    present = set(kinds)
    axes = {}
    left_kind = "prismatic" if "prismatic" in present else (kinds[0] if kinds else None)
    for kind in present:
        if kind == left_kind or len(present) == 1:
            axes[kind] = bottom
        elif "twin" not in axes:
            axes[kind] = axes["twin"] = bottom.twinx()
        else:
            axes[kind] = axes["twin"]
    for kind, ax in axes.items():
        if kind != "twin":
            ax.set_ylabel(f"joint position [{UNITS[kind][1]}]")
    return [axes[k] for k in kinds], kinds


def figure_grasps(
    columns: list[tuple[Grasp, GraspEvents, str | None]],
    threshold: float,
    goal: float | None = None,
    title: str = "",
    joint_kinds: dict[str, str] | None = None,
) -> Figure:
    """The paper's Fig. 4, one column per grasp (e.g. the stock JTC beside the tactile
    controller): forces with f_goal and f_theta above, the controlled joints' commanded and
    actual positions below (in mm or deg where `joint_kinds` says which), dashed lines at the
    events."""
    fig, axes = plt.subplots(
        2,
        len(columns),
        figsize=(7 if len(columns) == 1 else 5.5 * len(columns), 6),
        sharex=True,
        squeeze=False,
    )
    for col, (grasp, e, label) in enumerate(columns):
        top, bottom = axes[0, col], axes[1, col]
        for s, name in enumerate(grasp.sensors):
            top.plot(
                grasp.tactile_t,
                grasp.tactile[:, s],
                color=COLORS[s % len(COLORS)],
                lw=0.8,
                label=name,
            )
        _goal_line(top, grasp, goal)
        top.axhline(threshold, color="0.5", lw=0.8, ls=":", label=f"f_theta {threshold:g} N")
        top.set_ylabel("force [N]")
        top.legend(fontsize=7, loc="upper right")
        if label:
            top.set_title(label, fontsize=10)
        joint_axes, kinds = _joint_axes(bottom, grasp, joint_kinds)
        if not grasp.joints:
            bottom.set_ylabel("joint position")
        for j, name in enumerate(grasp.joints):
            color = COLORS[j % len(COLORS)]
            ax, scale = joint_axes[j], UNITS[kinds[j]][0]
            for t, values, style, what in (
                (grasp.joint_t, grasp.joint_position, "-", "actual"),
                (grasp.desired_t, grasp.desired, "--", "commanded"),
            ):
                if t is None or not t.size:
                    continue
                known = np.isfinite(values[:, j])
                ax.plot(
                    t[known],
                    values[known, j] * scale,
                    color=color,
                    lw=1.0 if what == "actual" else 0.8,
                    ls=style,
                    label=f"{name} {what}",
                )
        bottom.set_xlabel("time since the goal [s]")
        handles = [h for ax in set(joint_axes) for h in ax.get_legend_handles_labels()[0]]
        if handles:
            bottom.legend(handles=handles, fontsize=7, loc="upper right")
        for ax in (top, bottom):
            event_lines(ax, e)
            ax.grid(alpha=0.3)
            ax.set_xlim(0.0, max(e.end, 1e-3))
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def save(fig: Figure, path: Path, dpi: int = 110) -> Path:
    """Writes the figure (its format from the suffix) and closes it."""
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return Path(path)


def thin(t: np.ndarray, y: np.ndarray, points: int = MAX_POINTS):
    step = max(1, t.size // points)
    return t[::step], y[::step]


def _group_mean(items, points: int = 400):
    """The mean of a group's traces on a common time grid, over the grasps still running."""
    end = max(t[-1] for t, _ in items if t.size)
    grid = np.linspace(0.0, end, points)
    stacked = np.full((len(items), points), np.nan)
    for k, (t, force) in enumerate(items):
        if t.size > 1:
            inside = grid <= t[-1]
            stacked[k, inside] = np.interp(grid[inside], t, force)
    with np.errstate(invalid="ignore"):
        counts = np.isfinite(stacked).sum(axis=0)
        mean = np.nansum(stacked, axis=0) / np.maximum(counts, 1)
    return grid[counts > 0], mean[counts > 0]


def figure_comparison(
    traces: dict[str, list[tuple[np.ndarray, np.ndarray]]], threshold: float
) -> Figure:
    """The mean fingertip force of every grasp from its goal to its end (result or next
    goal): one colour and line style per group, thin lines per grasp, the group's mean thick."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    styles = cycle([(c, ls) for ls in LINESTYLES for c in COLORS])
    for group, items in traces.items():
        color, ls = next(styles)
        for t, force in items:
            ax.plot(t, force, color=color, ls=ls, lw=0.6, alpha=0.35)
        items = [(t, f) for t, f in items if t.size]
        if items:
            t, mean = _group_mean(items)
            ax.plot(t, mean, color=color, ls=ls, lw=2.0, label=f"{group} (n={len(items)})")
    ax.axhline(threshold, color="0.5", lw=0.8, ls=":", label=f"f_theta {threshold:g} N")
    ax.set_xlabel("time since the goal [s]")
    ax.set_ylabel("mean fingertip force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    return fig
