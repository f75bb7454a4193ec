"""The run's scalars as a Rerun recording (``RUN/training.rrd``), on a ``step`` timeline.

Entity paths: ``metrics/loss/{actor,critic}``, ``metrics/reward/{step,episode,average,evaluation}``.
The blueprint opens on one time-series view per group. It is written from the metrics files, so a
resumed run's recording is whole.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from primitives.runs.layout import RunLayout
from primitives.runs.metrics import read_metrics

TIMELINE = "step"
"""The recording's one timeline: environment steps of training."""

SERIES = {
    "metrics/loss/actor": ("steps", "actor_loss"),
    "metrics/loss/critic": ("steps", "critic_loss"),
    "metrics/reward/step": ("steps", "reward"),
    "metrics/reward/episode": ("episodes", "reward"),
    "metrics/reward/average": ("episodes", "average_reward"),
    "metrics/reward/evaluation": ("evaluations", "mean_reward"),
}
"""Entity path -> (metrics stream, column)."""


def blueprint() -> rrb.Blueprint:
    """Losses, training rewards and evaluation reward side by side."""
    return rrb.Blueprint(
        rrb.Grid(
            rrb.TimeSeriesView(origin="metrics/loss/actor", name="actor loss"),
            rrb.TimeSeriesView(origin="metrics/loss/critic", name="critic loss"),
            rrb.TimeSeriesView(origin="metrics/reward/evaluation", name="evaluation reward"),
            rrb.TimeSeriesView(
                origin="metrics/reward", contents=["metrics/reward/episode", "metrics/reward/average"],
                name="episode reward",
            ),
            rrb.TimeSeriesView(origin="metrics/reward/step", name="step reward"),
        ),
        collapse_panels=True,
    )


def write_recording(layout: RunLayout, path: str | Path | None = None) -> Path:
    """Write every series of the run's metrics to ``path`` (default ``RUN/training.rrd``)."""
    os.environ.setdefault("RERUN_ANALYTICS", "0")
    path = Path(path or layout.recording)
    streams = read_metrics(layout.metrics)
    rec = rr.RecordingStream("primitives_train", recording_id=layout.root.name)
    rec.save(path, default_blueprint=blueprint())
    for entity, (stream, column) in SERIES.items():
        steps, values = streams[stream]["step"], streams[stream][column]
        keep = ~np.isnan(values)
        if keep.any():
            rec.send_columns(
                entity,
                indexes=[rr.TimeColumn(TIMELINE, sequence=steps[keep].astype(np.int64))],
                columns=rr.Scalars.columns(scalars=values[keep]),
            )
    rec.flush()
    rec.disconnect()
    return path
