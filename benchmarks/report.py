"""Rebuild the thesis's tables 4 and 5 and its learning curves from our training runs (issue 6).

Reads every run directory of PRIMITIVE (default forward-to-goal) named ``ALGO-PRESET-sSEED`` in RUNS
(``benchmarks/learning_curve.py`` writes them) or ``PRIMITIVE-ALGO-PRESET-sSEED`` (the CLI's default),
runs the transfer tests on each run's best actor and on the primitive's scripted baseline in the
worlds its spec names, and writes into OUT (``forward_to_goal`` standing for the primitive's name):

- ``forward_to_goal.md``: table 4 (training) and table 5 (transfer) with the thesis's figures beside
  ours (mean ± std over seeds; for a primitive the thesis has no figures of, ours alone), success
  and collision rates, and the verdict on the thesis's claims;
- ``learning_curves.png``: evaluation reward against steps, mean and 95% bootstrap band over seeds;
- ``forward_to_goal.json``: every number in the report, per run, evaluation curves included.

Transfer results are cached in each run directory (``transfer/transfer.json``) and reused while
the run's best step, the test settings and the simulator (a digest of a fixed drive through every
world) are unchanged, so rerunning the report is cheap.

Run directories hold checkpoints and replay buffers and do not outlive the machine they trained
on; the JSON is committed. So the previous JSON (``--archive``) is read first: a run found there
whose directory is gone keeps its archived figures (its transfer results while they are still
valid), and a finished run directory replaces its archived record.

    .venv/bin/python benchmarks/report.py [--primitive forward-to-goal] [--runs runs/learning-curve]
        [--out benchmarks/results] [--archive OUT/forward_to_goal.json] [--episodes 50] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path

from study.gather import LOSS_WINDOW, RUN_NAME, Archive, Study, gather_runs
from study.stats import verdict
from study.tables import (
    curves_note,
    plot_curves,
    shift_table,
    shipped_primitives,
    shipped_table,
    summary_table,
    table4,
    table5,
    variant_notes,
)
from study.transfer import input_shift, transfer_results

from primitives.learners.loop import AVERAGE_WINDOW

TEMPLATE = (Path(__file__).parent / "study" / "report_template.md").read_text(encoding="utf-8")
"""The report's prose, with ``{name}`` fields for every figure and table (``study/report_template.md``)."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--primitive", default="forward-to-goal", help="registered primitive to report on")
    parser.add_argument("--runs", type=Path, default=Path("runs/learning-curve"))
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--archive", default=None,
                        help="an earlier report's JSON to take runs without a directory from "
                             "(default: OUT/forward_to_goal.json; 'none': the run directories alone)")
    parser.add_argument("--episodes", type=int, default=50, help="transfer-test episodes per world (thesis: 50)")
    parser.add_argument("--jobs", type=int, default=2, help="transfer tests in parallel")
    args = parser.parse_args()
    try:
        study = Study.of(args.primitive)
    except (KeyError, ValueError) as error:
        raise SystemExit(f"--primitive: {error}") from None
    markdown, numbers_path = args.out / f"{study.stem}.md", args.out / f"{study.stem}.json"

    archive_path = None if args.archive == "none" else Path(args.archive or numbers_path)
    archive = Archive.load(archive_path)
    run_dirs = {d.name: d for d in sorted(args.runs.iterdir()) if _is_run_of(d, study.primitive)} \
        if args.runs.is_dir() else {}
    runs = gather_runs(run_dirs, archive)
    if not runs.summaries:
        raise SystemExit(f"no finished runs named ALGO-PRESET-sSEED with a best actor in {args.runs}, and none "
                         f"archived in {archive_path}; train some with benchmarks/learning_curve.py")
    summaries = runs.summaries
    presets = [s for s in summaries if s.preset not in study.variants]  # variants are compared in training only

    transfers, baseline, untested = transfer_results(study, presets, runs, archive, args.runs, args.episodes,
                                                     args.jobs)
    tested = [s for s in presets if s.name in transfers]

    shipped = shipped_primitives(study, {s.name for s in summaries}, args.runs.name)
    shipped_runs = [Path(e["source_run"]).name for _, e in shipped]
    shifts = {name: archive.shifts[name] for name in shipped_runs if name in archive.shifts}
    shifts |= {name: input_shift(study, runs.directories[name] / "best" / "actor.pt")
               for name in shipped_runs if name in runs.directories}
    args.out.mkdir(parents=True, exist_ok=True)
    plot_curves(study, runs.curves, summaries, args.out / "learning_curves.png")
    report = TEMPLATE.format(
        generated=(
            f"Generated by `benchmarks/report.py --runs {args.runs} --episodes {args.episodes}` from the run "
            f"directories of `benchmarks/learning_curve.py` and, for runs whose directory is gone, the figures this "
            f"report archived in `{numbers_path.name}`. Runs: {', '.join(s.name for s in summaries)}."
            + (f" In progress, not in the tables: {', '.join(runs.in_progress)}." if runs.in_progress else "")
            + (f" Not in table 5: {', '.join(untested)} (the archived transfer results no longer match the simulator "
               "or the test settings, and the run directory with the actor is gone)." if untested else "")
        ),
        summary_table=summary_table(study, tested, transfers, baseline),
        average_window=AVERAGE_WINDOW, loss_window=LOSS_WINDOW,
        table4=table4(study, summaries), variant_notes=variant_notes(study, summaries),
        episodes=args.episodes, last_seed=args.episodes - 1, table5=table5(study, tested, transfers, baseline),
        shipped_table=shipped_table(shipped), shift_table=shift_table(study, shifts, shipped_runs),
        curves_note=curves_note(summaries, runs.curves, args.out),
        verdict=verdict(study, tested, transfers, baseline),
    ).removesuffix("\n")
    markdown.write_text(report + "\n")
    numbers = {"training": [asdict(s) for s in summaries], "curves": runs.curves, "transfer": transfers,
               "baseline": baseline, "shift": shifts}
    numbers_path.write_text(json.dumps(numbers, indent=1) + "\n")
    print(report)
    print(f"\nwrote {markdown}, {args.out / 'learning_curves.png'} and {numbers_path}")


def _is_run_of(directory: Path, primitive: str) -> bool:
    """Whether ``directory`` is a finished-or-not run of ``primitive`` with a best actor, by name and config."""
    match = RUN_NAME.match(directory.name)
    if not match or not (directory / "best" / "actor.pt").is_file():
        return False
    if match["primitive"] is not None:
        return match["primitive"] == primitive
    config = directory / "config.json"
    return config.is_file() and json.loads(config.read_text()).get("primitive") == primitive


if __name__ == "__main__":
    main()
