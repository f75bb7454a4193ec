"""What the training recording costs: env steps per second of a whole TD3 run with it off, on, and streamed live.

Each round trains the same short run (evaluations included, so the time of tracing them counts) three
ways, in turn so that machine noise hits all alike:

- off: no evaluation traces, nothing streamed (only the scalars, written at the end as before);
- traced: every evaluation's paths and its first episode kept in ``RUN/evaluations`` (the default);
- live: traced, and streamed as it trains (``primitives train --connect``) to a headless Rerun gRPC
  server (``rerun --serve-grpc``, started here), the way a viewer would receive it.

It prints the median steps/s of each and their ratios to off (the target: traced and live within 5%).

    .venv/bin/python benchmarks/recording_cost.py [--steps 6000] [--eval-every 1000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("RERUN_ANALYTICS", "0")

from primitives.learners import OffPolicyTrainer, resolve_config  # noqa: E402
from primitives.runs.recording import LiveRecording  # noqa: E402

MODES = ("off", "traced", "live")


def rate(mode: str, steps: int, eval_every: int, url: str) -> float:
    """Env steps per second of one run of ``steps`` in ``mode``, from start to finish (report excluded)."""
    config = resolve_config("forward-to-goal", "td3", "tuned", total_steps=steps, learning_starts=min(1000, steps // 2),
                            eval_every=eval_every)
    run_dir = tempfile.mkdtemp(prefix=f"recording-{mode}-")
    try:
        trainer = OffPolicyTrainer.create(config, run_dir, async_env=True)
        trainer.write_report = lambda: None  # the end-of-run report is the same for all three
        trainer.trace_evaluations = mode != "off"
        if mode == "live":
            trainer.live = LiveRecording(trainer.layout, connect=url)
        start = time.perf_counter()
        trainer.run(progress=False)
        return steps / (time.perf_counter() - start)
    finally:
        shutil.rmtree(run_dir, ignore_errors=True)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--eval-every", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    port = _free_port()
    server = subprocess.Popen([str(Path(sys.executable).with_name("rerun")), "--serve-grpc", "--port", str(port),
                               "--server-memory-limit", "256MiB"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"rerun+http://127.0.0.1:{port}/proxy"
    rates: dict[str, list[float]] = {mode: [] for mode in MODES}
    try:
        time.sleep(2.0)  # the server's start
        for round_ in range(args.rounds):
            for mode in MODES:
                rates[mode].append(rate(mode, args.steps, args.eval_every, url))
                print(f"round {round_ + 1}: {mode:6s} {rates[mode][-1]:7.1f} steps/s", flush=True)
    finally:
        server.terminate()
        server.wait(timeout=10)
    off = statistics.median(rates["off"])
    print(f"\n{args.steps} steps, an evaluation (10 episodes) every {args.eval_every}, median of {args.rounds} rounds")
    for mode in MODES:
        median = statistics.median(rates[mode])
        print(f"  {mode:6s} {median:7.1f} steps/s   {median / off:5.3f} x off")


if __name__ == "__main__":
    main()
