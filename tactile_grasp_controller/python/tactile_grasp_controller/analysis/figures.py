"""The paper's Fig. 4 for one recorded grasp, and a comparison of many."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tactile_grasp_controller.analysis.grasp_metrics import GraspEvents, goal_forces
from tactile_grasp_controller.analysis.recording import Grasp

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
MAX_POINTS = 4000  # per trace in the comparison figure


def event_lines(ax, e: GraspEvents) -> None:
    marks = [
        (t, f"contact {i + 1}")
        for i, t in enumerate(sorted(t for t in e.first_contact if t is not None))
    ]
    marks += [(e.force_closure, "force closure"), (e.target_reached, "target"), (e.end, "end")]
    merged: dict[float, list[str]] = {}
    for t, label in marks:
        if t is not None:
            merged.setdefault(round(t, 3), []).append(label)
    for t, labels in merged.items():
        ax.axvline(t, color="0.4", ls="--", lw=0.8)
        ax.text(
            t,
            1.0,
            " " + " / ".join(labels),
            transform=ax.get_xaxis_transform(),
            fontsize=7,
            va="top",
            rotation=90,
            color="0.3",
        )


def figure_grasp(
    grasp: Grasp,
    e: GraspEvents,
    path: Path,
    threshold: float,
    goal: float | None = None,
    title: str | None = None,
) -> Path:
    """Forces with f_goal and f_theta; commanded and actual joint positions; event lines."""
    title = title or f"{grasp.bag.name}, grasp {grasp.index} ({grasp.controller})"
    return figure_grasps([(grasp, e, None)], path, threshold, goal, title)


def figure_grasps(
    columns: list[tuple[Grasp, GraspEvents, str | None]],
    path: Path,
    threshold: float,
    goal: float | None = None,
    title: str = "",
) -> Path:
    """The paper's Fig. 4, one column per grasp (e.g. the stock JTC beside the tactile
    controller): forces with f_goal and f_theta above, commanded and actual joint positions
    below, dashed lines at the events."""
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
        goals = goal_forces(grasp, goal)
        if goals is not None:
            for value in sorted(set(np.round(goals, 6))):
                top.axhline(value, color="k", lw=0.8, label=f"f_goal {value:g} N")
        top.axhline(threshold, color="0.5", lw=0.8, ls=":", label=f"f_theta {threshold:g} N")
        top.set_ylabel("force [N]")
        top.legend(fontsize=7, loc="upper right")
        if label:
            top.set_title(label, fontsize=10)
        for j, name in enumerate(grasp.joints):
            color = COLORS[j % len(COLORS)]
            if grasp.joint_t.size:
                bottom.plot(
                    grasp.joint_t,
                    grasp.joint_position[:, j] * 1e3,
                    color=color,
                    lw=1.0,
                    label=f"{name} actual",
                )
            if grasp.desired_t.size:
                bottom.plot(
                    grasp.desired_t,
                    grasp.desired[:, j] * 1e3,
                    color=color,
                    lw=0.8,
                    ls="--",
                    label=f"{name} commanded",
                )
        bottom.set_ylabel("joint position [mm]")
        bottom.set_xlabel("time since the goal [s]")
        bottom.legend(fontsize=7, loc="upper right")
        for ax in (top, bottom):
            event_lines(ax, e)
            ax.grid(alpha=0.3)
            ax.set_xlim(0.0, max(e.end, 1e-3))
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def thin(t: np.ndarray, y: np.ndarray, points: int = MAX_POINTS):
    step = max(1, t.size // points)
    return t[::step], y[::step]


def figure_comparison(
    traces: dict[str, list[tuple[np.ndarray, np.ndarray]]], path: Path, threshold: float
) -> Path:
    """The mean fingertip force of every grasp, one colour per group, from the goal on."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for g, (group, items) in enumerate(traces.items()):
        for k, (t, force) in enumerate(items):
            ax.plot(
                t,
                force,
                color=COLORS[g % len(COLORS)],
                lw=0.8,
                alpha=0.7,
                label=group if k == 0 else None,
            )
    ax.axhline(threshold, color="0.5", lw=0.8, ls=":", label=f"f_theta {threshold:g} N")
    ax.set_xlabel("time since the goal [s]")
    ax.set_ylabel("mean fingertip force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
