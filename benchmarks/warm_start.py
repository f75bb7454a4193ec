r"""Warm start measured: a primitive trained from forward-to-goal's weights against the same trained from scratch.

A warm run is ``primitives train PRIMITIVE --preset tuned --seed S --init-from FTG_RUN``: its actor and
critics start as the forward-to-goal run's (the shipped version's source run by default; the
observation normaliser, optimisers and replay start fresh, ``TD3.load_networks``). Everything else is
the scratch run's, seed for seed. ``--train`` runs the missing warm runs first (one at a time).

From each run's own training evaluations (``metrics/evaluations.csv``: every 5k env steps, 20
episodes of the training distribution, the primitive's finish rule) it reports the env steps to the
first evaluation with success >= 90% and the success at each evaluation, per seed, and plots the
success curves of both.

    .venv/bin/python benchmarks/warm_start.py --primitive turn [--seeds 0 1 2 3 4] [--train] \
        [--scratch 'runs/turn/sym-s{seed}'] [--warm 'runs/turn/warm-s{seed}'] [--out benchmarks/results]

Writes ``OUT/warm_start_PRIMITIVE.md``, ``.json`` and ``.png``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
from pathlib import Path

from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.export import ArtifactStore
from primitives.runs.layout import RunLayout
from primitives.runs.status import is_finished
from primitives.tables import markdown_table

THRESHOLD = 0.9


def curve(run_dir: Path) -> list[tuple[int, float]]:
    """``(step, success rate)`` of every training evaluation of the run."""
    with open(run_dir / "metrics" / "evaluations.csv", newline="") as f:
        return [(int(r["step"]), float(r["success_rate"])) for r in csv.DictReader(f)]


def steps_to(points: list[tuple[int, float]], threshold: float = THRESHOLD) -> int | None:
    """Env steps of the first evaluation at or above ``threshold`` (None: never)."""
    return next((step for step, rate in points if rate >= threshold), None)


def source_run() -> str:
    """The shipped forward-to-goal version's training run."""
    store = ArtifactStore()
    _, version = store.resolve("forward-to-goal")
    return store.manifest(f"forward-to-goal@{version}")["source_run"]["path"]


def finished(run_dir: Path) -> bool:
    return is_finished(RunLayout(run_dir))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--primitive", default="turn")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--scratch", default="runs/{primitive}/sym-s{seed}")
    parser.add_argument("--warm", default="runs/{primitive}/warm-s{seed}")
    parser.add_argument("--source", default=None, help="forward-to-goal run to start from (default: the shipped one's)")
    parser.add_argument("--train", action="store_true", help="train the missing warm runs first")
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args(argv)
    source = args.source or source_run()
    runs = {kind: {s: Path(pattern.format(primitive=args.primitive, seed=s)) for s in args.seeds}
            for kind, pattern in (("scratch", args.scratch), ("warm", args.warm))}
    if args.train:
        for seed, run in runs["warm"].items():
            if not finished(run):
                command = [str(Path(sys.executable).parent / "primitives"), "train", args.primitive, "--preset",
                           "tuned", "--seed", str(seed), "--init-from", source, "--out", str(run), "--no-progress"]
                subprocess.run(command, check=True)
    curves = {kind: {s: curve(r) for s, r in by_seed.items() if finished(r)} for kind, by_seed in runs.items()}
    if not all(curves.values()):
        missing = [kind for kind, by_seed in curves.items() if not by_seed]
        raise SystemExit(f"no finished {' or '.join(missing)} runs ({args.scratch!r}, {args.warm!r}); train them "
                         f"first (--train trains the warm ones; the scratch ones are `primitives train "
                         f"{args.primitive} --preset tuned --seed S --out ...`). Nothing was written.")
    atomic_write_json(args.out / f"warm_start_{args.primitive}.json", {"source": source, "curves": curves})
    text = render(args, source, curves)
    atomic_write_text(args.out / f"warm_start_{args.primitive}.md", text)
    plot(args.primitive, curves, args.out / f"warm_start_{args.primitive}.png")
    print(text)
    return 0


def render(args, source: str, curves: dict) -> str:
    rows = []
    for kind, by_seed in curves.items():
        for seed, points in sorted(by_seed.items()):
            reached = steps_to(points)
            rows.append([kind, str(seed), str(reached or "never"), " ".join(f"{r:.0%}" for _, r in points)])
    summary = []
    for kind, by_seed in curves.items():
        reached = [steps_to(p) for p in by_seed.values()]
        hits = [r for r in reached if r is not None]
        median = f"{statistics.median(hits):.0f}" if hits else "-"
        summary.append(f"- {kind}: {len(hits)} of {len(reached)} seeds reach {THRESHOLD:.0%}; "
                       f"median {median} env steps")
    return "\n".join([
        f"# Warm start: {args.primitive} from forward-to-goal's weights against from scratch", "",
        f"`.venv/bin/python benchmarks/warm_start.py --primitive {args.primitive}`; warm runs start from `{source}`.",
        "Success: the primitive's finish rule over 20 episodes of its training distribution, every 5k env steps "
        "(the first 5k are the scripted warm-up, so the first point is the starting actor).", "",
        markdown_table(["start", "seed", f"env steps to {THRESHOLD:.0%}", "success at each evaluation"], rows), "",
        *summary, ""])


def plot(primitive: str, curves: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for kind, color in (("scratch", "tab:blue"), ("warm", "tab:orange")):
        for k, points in enumerate(curves.get(kind, {}).values()):
            steps, rates = zip(*points, strict=True)
            ax.plot(steps, [100 * r for r in rates], color=color, alpha=0.7, label=kind if k == 0 else None)
    ax.axhline(100 * THRESHOLD, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("env steps")
    ax.set_ylabel("training evaluation success (%)")
    ax.set_title(f"{primitive}: warm start from forward-to-goal vs scratch, one line per seed")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
