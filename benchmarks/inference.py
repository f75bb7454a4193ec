"""Latency of one action: the exported ONNX actor (onnxruntime) beside the torch actor (eager), same process.

For one observation and for a batch of 64, both runtimes are timed call by call on the same
observations (recorded from the forward-to-goal training world), in interleaved rounds so machine
noise hits both alike; the table gives the median and the 99th percentile in microseconds. Calls
cycle through 64 observations (4 batches): cycling through all 1,000 would stream 1.6 MB through
the cache beside the 1.15 MB of weights and time the harness's cache misses rather than inference.

- ``OnnxPolicy.act`` is what the composer calls: input checks (shape, dtype, finite) included.
- ``session.run`` is the bare onnxruntime call on the same session, to show what the checks cost.
- torch eager is ``actor(torch.from_numpy(obs))`` under ``torch.inference_mode()``, numpy out.

By default the actor is a fresh thesis-sized one (414 -> 400 -> 300 -> 2, with an observation
normaliser) exported into a temporary store; ``--ref NAME@VERSION`` times an exported version of
the store instead (``--store DIR``, else the usual store rule), with the torch actor of its source
run (``best/actor.pt``).

    .venv/bin/python benchmarks/inference.py [--ref forward-to-goal@1 [--store DIR]] [--calls 4000]
        [--rounds 5] [--torch-threads N]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from primitives import get_spec
from primitives.export import OnnxPolicy, load, register_run
from primitives.export.parity import record_observations
from primitives.learners import Actor
from primitives.learners.actor_file import load_actor, save_actor
from primitives.runs import RunLayout

TARGET_US = 25.0
"""The issue's target for the onnxruntime single-observation median."""
TORCH_REFERENCE_US = 45.0
"""Torch eager single-observation median the issue quotes for this CPU."""


def _fresh_export(store: Path, obs: np.ndarray) -> tuple[OnnxPolicy, Actor]:
    torch.manual_seed(0)
    actor = Actor(414, 2, normalize_obs=True)
    actor.train()
    actor.update_normalizer(torch.from_numpy(obs))
    actor.eval()
    layout = RunLayout(store.parent / "bench-run")
    layout.best.mkdir(parents=True)
    config = {
        "primitive": "forward-to-goal",
        "algo": "td3",
        "preset": "thesis",
        "seed": 0,
        "total_steps": 0,
        "world": "training",
    }
    evaluation = {
        "step": 0,
        "mean_reward": 0.0,
        "std_reward": 0.0,
        "episode_rewards": [],
        "success_rate": 0.0,
        "collision_rate": 0.0,
    }
    layout.config.write_text(json.dumps(config))
    layout.status.write_text(json.dumps({"state": "finished", "step": 0}))
    layout.best_evaluation.write_text(json.dumps(evaluation))
    save_actor(actor, layout.best_actor)
    manifest = register_run(layout.root, store, env_observations=obs)
    return load(f"forward-to-goal@{manifest['version']}", store), actor


def _stored_export(ref: str, store: Path | None) -> tuple[OnnxPolicy, Actor]:
    policy = load(ref, store)
    actor_path = RunLayout(Path(policy.manifest["source_run"]["path"])).best_actor
    return policy, load_actor(actor_path)


def _time_calls(fn: Callable[[np.ndarray], object], inputs: list[np.ndarray], calls: int) -> np.ndarray:
    for i in range(200):  # warm-up
        fn(inputs[i % len(inputs)])
    samples = np.empty(calls)
    clock = time.perf_counter_ns
    for i in range(calls):
        x = inputs[i % len(inputs)]
        start = clock()
        fn(x)
        samples[i] = clock() - start
    return samples / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ref", default=None, help="time NAME@VERSION of the store instead of a fresh export")
    parser.add_argument("--store", type=Path, default=None, help="store of --ref (default: the store rule)")
    parser.add_argument("--calls", type=int, default=4000, help="timed calls per case and round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--torch-threads", type=int, default=None, help="torch intra-op threads (default: torch's)")
    args = parser.parse_args()
    if args.torch_threads:
        torch.set_num_threads(args.torch_threads)

    obs = record_observations(get_spec("forward-to-goal"), 1000, seed=0)
    with tempfile.TemporaryDirectory() as tmp:
        policy, actor = _stored_export(args.ref, args.store) if args.ref else _fresh_export(Path(tmp) / "store", obs)
        session = policy._session  # the bare call, for comparison only
        singles = [np.ascontiguousarray(o) for o in obs[::16][:64]]
        batches = [np.ascontiguousarray(obs[i : i + 64]) for i in range(0, 4 * 250, 250)]

        def torch_eager(x: np.ndarray) -> np.ndarray:
            with torch.inference_mode():
                return actor(torch.from_numpy(x)).numpy()

        cases: dict[str, tuple[Callable, list[np.ndarray]]] = {
            "1 obs    onnxruntime  OnnxPolicy.act": (policy.act, singles),
            "1 obs    onnxruntime  session.run": (lambda x: session.run(["action"], {"obs": x[None]}), singles),
            "1 obs    torch eager": (lambda x: torch_eager(x[None]), singles),
            "64 obs   onnxruntime  OnnxPolicy.act": (policy.act, batches),
            "64 obs   torch eager": (torch_eager, batches),
        }
        samples: dict[str, list[np.ndarray]] = {name: [] for name in cases}
        for _ in range(args.rounds):  # interleaved rounds
            for name, (fn, inputs) in cases.items():
                samples[name].append(_time_calls(fn, inputs, args.calls))

    print(
        f"{policy.ref}: {args.rounds} rounds x {args.calls} calls per case; torch threads {torch.get_num_threads()}, "
        "onnxruntime 1 thread"
    )
    print(f"{'case':40s}{'median us':>11s}{'p99 us':>9s}")
    medians = {}
    for name, runs in samples.items():
        all_samples = np.concatenate(runs)
        medians[name] = float(np.median(all_samples))
        print(f"{name:40s}{medians[name]:11.1f}{np.percentile(all_samples, 99):9.1f}")
    ort_single = medians["1 obs    onnxruntime  OnnxPolicy.act"]
    torch_single = medians["1 obs    torch eager"]
    verdict = "meets" if ort_single < TARGET_US else "misses"
    print(
        f"onnxruntime single-observation median {ort_single:.1f} us {verdict} the target < {TARGET_US:g} us; "
        f"torch eager {torch_single:.1f} us here (issue's reference: about {TORCH_REFERENCE_US:g} us), "
        f"{torch_single / ort_single:.1f}x slower"
    )


if __name__ == "__main__":
    main()
