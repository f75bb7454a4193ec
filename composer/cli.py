"""The composer's ``primitives`` subcommands: ``compose``, ``evaluate`` and ``demo``.

Plugged in through the ``diffdrive_primitives.commands`` entry point (``add_parsers``).
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
from dataclasses import replace
from pathlib import Path

from composer.chaining import check_chaining
from composer.recording import RunRecorder
from composer.results import episode_line, episode_table, summary_line
from composer.runner import TaskRunner
from composer.skill import SCRIPTED_VERSION, Skill, load_skill, parse_skill_ref, scripted_skill, skills_for
from composer.task import shipped_tasks
from composer.task_parser import load_task
from composer.transfer import TRANSFER_WORLDS, TransferConfig, evaluate
from composer.variations import KNOWN as VARIATION_KEYS
from composer.variations import load_variations, parse_assignments
from primitives.atomic import atomic_write_json, check_writable

DEFAULT_VIEWER_URL = "rerun+http://127.0.0.1:9876/proxy"
"""Where ``--connect`` streams to when given without a URL (a local ``rerun`` viewer)."""


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add ``compose``, ``evaluate`` and ``demo`` to the ``primitives`` command line."""
    compose = subparsers.add_parser(
        "compose", help="run a task made of primitives and record it",
        description="Run a task file's steps (primitives toward goals) for some episodes, print each step's outcome "
                    f"and write a Rerun recording. Shipped tasks: {', '.join(shipped_tasks())}.",
    )
    compose.add_argument("task", help="a task TOML file, or the name of a shipped task (e.g. route)")
    compose.add_argument("--episodes", type=int, default=1, help="episodes to run (default 1)")
    compose.add_argument("--seed", type=int, default=0, help="episode k is reset with seed S+k (default 0)")
    compose.add_argument("--rrd", help="recording to write (default runs/compose/TASK-seedS.rrd)")
    compose.add_argument("--json", help="also write the outcomes as JSON here")
    compose.add_argument("--scripted", action="store_true",
                         help="run every step with the scripted controller instead of the registry's exports")
    compose.add_argument("--guard", action=argparse.BooleanOptionalAction, default=None,
                         help="let the safety guard brake, or not (default: the task file's guard setting)")
    compose.add_argument("--skip-chain-check", action="store_true", help="run even if steps cannot chain")
    _add_connect(compose)
    compose.set_defaults(func=run_compose)

    ev = subparsers.add_parser(
        "evaluate", help="transfer tests on unseen worlds (the thesis's table 5)",
        description="Run primitives on unseen worlds and print the thesis's table 5 layout (reward: equations 1-5) "
                    "with arrive, pass-through and collision rates, goals reached, final distance and steps to "
                    "arrive; writes transfer.json, transfer.md and a recording. --set varies the worlds.",
    )
    ev.add_argument("primitives", nargs="+", metavar="PRIMITIVE[@VERSION]",
                    help=f"one or more, e.g. forward-to-goal@3 forward-to-goal@{SCRIPTED_VERSION}")
    ev.add_argument("--worlds", default=",".join(TRANSFER_WORLDS), help="comma-separated worlds (default: the three)")
    ev.add_argument("--episodes", type=int, default=50, help="episodes per world and primitive (default 50)")
    ev.add_argument("--episode-steps", type=int, default=400, help="env steps per episode (default 400)")
    ev.add_argument("--seed", type=int, default=0, help="episode k is reset with seed S+k (default 0)")
    ev.add_argument("--out", default="runs/evaluate", help="folder for transfer.json/.md/.rrd (default runs/evaluate)")
    ev.add_argument("--rrd", help="recording to write (default OUT/transfer.rrd)")
    ev.add_argument("--record-episodes", type=int, default=1,
                    help="episodes per world and primitive recorded in full (default 1)")
    ev.add_argument("--guard", action=argparse.BooleanOptionalAction, default=False,
                    help="let the safety guard brake, or not (default --no-guard: the primitives alone)")
    ev.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="variations",
                    help="vary every world or its env, e.g. goal_distance=7, front_wall=none, half_width=1.5, "
                         f"wheel_friction=0.7; keys: {', '.join(VARIATION_KEYS)}")
    ev.add_argument("--variations", metavar="FILE.toml", dest="variations_file",
                    help="the same keys as a flat TOML table (--set entries override it)")
    _add_connect(ev)
    ev.set_defaults(func=run_evaluate)

    demo = subparsers.add_parser(
        "demo", help="the transfer tests in a minute, with a recording to open",
        description="Run the transfer tests with the shipped TD3 forward-to-goal (the latest TD3 export; the "
                    "scripted controller if none is exported), print the table and the command that opens the "
                    "recording.",
    )
    demo.add_argument("--episodes", type=int, default=3, help="episodes per world (default 3)")
    demo.add_argument("--out", default="runs/demo", help="output folder (default runs/demo)")
    demo.set_defaults(func=run_demo)


def _add_connect(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--connect", nargs="?", const=DEFAULT_VIEWER_URL, metavar="URL",
                        help=f"also stream to a running viewer (default URL {DEFAULT_VIEWER_URL})")


def viewer_command(path: str | Path) -> str:
    """The command that opens a recording: the venv's ``rerun`` when there is one, else ``rerun``."""
    exe = Path(sys.executable).parent / "rerun"
    if exe.exists():
        relative = os.path.relpath(exe)
        return f"{exe if relative.startswith('..') else relative} {path}"
    return f"rerun {path}"


def _warn_stream(recorder: RunRecorder) -> None:
    if recorder.stream_error:
        print(f"warning: streaming to the viewer failed ({recorder.stream_error}); the recording file is complete",
              file=sys.stderr)


def run_compose(args: argparse.Namespace) -> int:
    """``primitives compose``: check the chaining, run, print per-step and per-task outcomes, record."""
    task = load_task(args.task)
    rrd = Path(args.rrd) if args.rrd else Path("runs/compose") / f"{task.name}-seed{args.seed}.rrd"
    for path in (rrd, *([Path(args.json)] if args.json else [])):
        check_writable(path.parent)  # before the episodes, not after them
    if args.guard is not None:
        task = replace(task, guard=replace(task.guard, enabled=args.guard))
    try:
        skills = skills_for(task, scripted=args.scripted)
    except ValueError as error:
        raise ValueError(f"{error}; or pass --scripted to run the scripted controller") from None
    report = check_chaining(task, [s.initiation for s in skills])
    print(f"task {task.name!r} in {task.world.name}: {len(task.steps)} steps, {args.episodes} episode(s), "
          f"seed {args.seed}, guard {'on' if task.guard.enabled else 'off'}")
    print(report.summary())
    for handoff in report.broken + report.at_run_time:
        print("  " + handoff.describe())
    if not args.skip_chain_check:
        report.raise_if_broken(task)
    agents = ", ".join(dict.fromkeys(skill.ref for skill in skills))
    with RunRecorder(rrd, connect=args.connect, name=f"compose {task.name}",
                     title=f"{task.name} in {task.world.name}: {agents}") as recorder, \
            TaskRunner(task, skills, observer=recorder) as runner:
        results = runner.run(args.episodes, args.seed)
    _warn_stream(recorder)
    for result in results:
        print(episode_line(result))
        print(textwrap.indent(episode_table(result), "  "))
    print(summary_line(results))
    if args.json:
        atomic_write_json(args.json, {"task": task.name, "source": task.source, "seed": args.seed,
                                      "episodes": [r.to_dict() for r in results]})
        print(f"outcomes: {args.json}")
    print(f"recording: {rrd}\nopen it with: {viewer_command(rrd)}")
    return 0


def _run_transfer(skills: list[Skill], config: TransferConfig, out: Path, rrd: Path, connect: str | None) -> None:
    if len({s.primitive for s in skills}) > 1:
        raise ValueError(f"evaluate one primitive at a time (versions may differ); got {[s.ref for s in skills]}")
    agents = ", ".join(skill.ref for skill in skills)
    with RunRecorder(rrd, connect=connect, name="transfer tests", scenes=config.worlds,
                     title=f"{agents} in {', '.join(config.worlds)} (the car of {config.worlds[0]})") as recorder:
        report = evaluate(skills, config, recorder, progress=lambda line: print(line, flush=True))
    _warn_stream(recorder)
    print()
    print(report.text())
    json_path, md_path = report.write(out)
    print(f"\nresults: {json_path} and {md_path}\nrecording: {rrd}\nopen it with: {viewer_command(rrd)}")


def run_evaluate(args: argparse.Namespace) -> int:
    """``primitives evaluate``: the transfer tests for one or more versions of a primitive."""
    skills = [load_skill(*parse_skill_ref(ref)) for ref in args.primitives]
    worlds = tuple(w.strip() for w in args.worlds.split(",") if w.strip())
    variations = load_variations(args.variations_file) if args.variations_file else {}
    variations.update(parse_assignments(args.variations))
    config = TransferConfig(worlds, args.episodes, args.seed, args.episode_steps, args.guard, args.record_episodes,
                            variations)
    out = check_writable(args.out)
    rrd = Path(args.rrd) if args.rrd else out / "transfer.rrd"
    check_writable(rrd.parent)
    _run_transfer(skills, config, out, rrd, args.connect)
    return 0


def demo_skill() -> tuple[Skill, str]:
    """The latest TD3 export of forward-to-goal (else the latest export), or the scripted controller."""
    try:
        skill = load_skill("forward-to-goal", latest_version_by("forward-to-goal", "td3"))
        m = skill.manifest
        return skill, (f"using the exported primitive {skill.ref}: {skill.algorithm}, preset {m.get('preset', '?')}, "
                       f"seed {m.get('seed', '?')}, best of {m.get('training_steps', '?')} training steps")
    except (ValueError, LookupError, FileNotFoundError, ImportError) as error:
        return scripted_skill(), f"no exported forward-to-goal to load ({error}); using the scripted controller"


def latest_version_by(primitive: str, algorithm: str) -> str | None:
    """The newest version of ``primitive`` in the store trained with ``algorithm``; None if there is none."""
    from primitives.export import ArtifactStore

    versions = ArtifactStore().index().get(primitive, {})
    chosen = [v for v, entry in versions.items() if str(entry.get("algorithm", "")).lower() == algorithm]
    return str(max(chosen, key=int)) if chosen else None


def run_demo(args: argparse.Namespace) -> int:
    """``primitives demo``: a short transfer test with a recording, no arguments needed."""
    skill, note = demo_skill()
    print(note)
    skills = [skill] if skill.version == SCRIPTED_VERSION else [skill, scripted_skill()]
    config = TransferConfig(TRANSFER_WORLDS, args.episodes, 0, 400, False, args.episodes)
    out = check_writable(args.out)
    _run_transfer(skills, config, out, out / "transfer.rrd", None)
    return 0


__all__ = [
    "add_parsers", "demo_skill", "latest_version_by", "run_compose", "run_demo", "run_evaluate", "viewer_command",
]
