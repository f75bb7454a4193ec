"""The table a sweep ends with: each run's outcome, steps, best and last evaluation (Markdown).

The data is ``results.sweep_runs``'s and the runner's ``SweepOutcome``; this module only presents it.
"""

from __future__ import annotations

from collections.abc import Sequence

from primitives.sweep.config import SweepConfig
from primitives.sweep.results import SweepRun


def summary_table(runs: Sequence[SweepRun], trial_states: dict[str, str]) -> str:
    """A Markdown table of every run: Tune's state, the run's status, steps, best and last evaluation."""
    lines = ["| run | trial | run status | steps | best reward | last eval reward (step) | success | collisions |",
             "|-----|-------|------------|-------|-------------|-------------------------|---------|------------|"]
    for run in runs:
        ev = run.evaluation
        best = f"{ev['best_reward']:.1f}" if "best_reward" in ev else "-"
        last = f"{ev['eval_reward']:.1f} ({ev['eval_step']})" if ev else "-"
        success = f"{ev['success_rate']:.0%}" if ev else "-"
        collisions = f"{ev['collision_rate']:.0%}" if ev else "-"
        lines.append(f"| {run.name} | {trial_states.get(run.name, '-')} | {run.state} | {run.step}/{run.total_steps} "
                     f"| {best} | {last} | {success} | {collisions} |")
    return "\n".join(lines)


def describe_outcome(outcome, sweep: SweepConfig) -> str:
    """The summary table, each failed trial's error, and what to do next (``outcome``: a ``SweepOutcome``)."""
    lines = [f"sweep {sweep.name}: {outcome.finished} of {outcome.trial_count} runs finished in "
             f"{outcome.wall_s:.0f} s; results in {outcome.sweep_dir}", ""]
    if outcome.runs:
        lines += [summary_table(outcome.runs, outcome.trial_states), ""]
    lines += [f"{name} failed: {error}" for name, error in sorted(outcome.errors.items())]
    stopped = [n for n, s in outcome.trial_states.items() if s == "STOPPED"]
    unstarted = outcome.trial_count - len(outcome.trial_states)
    if unstarted:
        lines.append(f"{unstarted} runs did not start")
    if outcome.errors or unstarted or (stopped and sweep.scheduler is None):
        lines.append(f"continue it with: primitives sweep {sweep.source} --resume")
    elif stopped:
        lines.append(f"{len(stopped)} runs stopped early by ASHA (an interrupted one continues with --resume)")
    if outcome.runs:
        lines.append(f"export a run with: primitives export {outcome.runs[0].root}")
    return "\n".join(lines)


__all__ = ["describe_outcome", "summary_table"]
