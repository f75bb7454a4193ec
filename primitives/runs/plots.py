"""PNG curves of a run's metrics (the thesis's figures 17 to 22), drawn without a screen."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from primitives.runs.layout import RunLayout
from primitives.runs.metrics import read_metrics

SMOOTHING = 100
"""Window (rows) of the running mean drawn over noisy per-step curves."""

PLOTS = {
    "actor_loss": ("steps", "actor_loss", "actor loss (-Q)"),
    "critic_loss": ("steps", "critic_loss", "critic loss"),
    "average_reward": ("episodes", "average_reward", "average episode reward (last 100)"),
    "evaluation_reward": ("evaluations", "mean_reward", "evaluation reward (mean of episodes)"),
    "episode_reward": ("episodes", "reward", "episode reward"),
    "step_reward": ("steps", "reward", "step reward"),
}
"""File stem -> (stream, column, title)."""


def _running_mean(values: np.ndarray, window: int) -> np.ndarray:
    kernel = np.ones(window) / window
    return np.convolve(values, kernel, mode="valid") if len(values) >= window else values


def _draw(ax, streams: dict, stream: str, column: str, title: str) -> None:
    data = streams[stream]
    steps, values = data["step"], data[column]
    keep = ~np.isnan(values)
    steps, values = steps[keep], values[keep]
    ax.set_title(title)
    ax.set_xlabel("environment step")
    ax.grid(alpha=0.3)
    if len(values) == 0:
        ax.text(0.5, 0.5, "no data yet", ha="center", va="center", transform=ax.transAxes)
        return
    if stream == "evaluations":
        std = data["std_reward"][keep]
        ax.plot(steps, values, marker="o")
        ax.fill_between(steps, values - std, values + std, alpha=0.2)
    elif stream == "steps":
        ax.plot(steps, values, alpha=0.25, linewidth=0.5)
        smooth = _running_mean(values, SMOOTHING)
        ax.plot(steps[len(steps) - len(smooth):], smooth, label=f"running mean ({SMOOTHING})")
        ax.legend(loc="best")
    else:
        ax.plot(steps, values)


def write_plots(layout: RunLayout) -> list[Path]:
    """One PNG per curve in ``RUN/plots/`` plus ``overview.png`` with all six; returns the paths."""
    streams = read_metrics(layout.metrics)
    layout.plots.mkdir(parents=True, exist_ok=True)
    paths = []
    for stem, (stream, column, title) in PLOTS.items():
        fig = Figure(figsize=(6, 4))
        fig.subplots_adjust(left=0.12, right=0.97, bottom=0.13, top=0.9)
        _draw(fig.add_subplot(), streams, stream, column, title)
        path = layout.plots / f"{stem}.png"
        fig.savefig(path, dpi=100)
        paths.append(path)
    fig = Figure(figsize=(15, 8))
    fig.subplots_adjust(left=0.05, right=0.98, bottom=0.07, top=0.95, wspace=0.25, hspace=0.35)
    for i, (stream, column, title) in enumerate(PLOTS.values()):
        _draw(fig.add_subplot(2, 3, i + 1), streams, stream, column, title)
    overview = layout.plots / "overview.png"
    fig.savefig(overview, dpi=80)
    return [*paths, overview]
