"""Evaluations in a child process, so that they run on another core while training goes on.

An evaluation reads nothing the training changes: a copy of the actor taken at its step, and the run's
fixed evaluation seeds. So it can run beside the training and its result be recorded when it comes,
with the same numbers as when the loop waits for it (``evaluate`` here and there: the same actor, the
same episodes, one torch thread). The child is spawned, not forked, because it runs torch.
"""

from __future__ import annotations

import io
import multiprocessing as mp
import signal
import traceback
from collections import deque
from pathlib import Path
from typing import Any

import torch

from primitives.learners.config import RunConfig
from primitives.learners.evaluation import Evaluation, evaluate_traced
from primitives.learners.networks import Actor


def _serve(conn, config: dict[str, Any], seeds: list[int]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and closes the pipe
    import primitives  # noqa: F401  (registers the primitives in this fresh interpreter)
    from primitives.learners.env_worker import make_run_env

    torch.set_num_threads(1)
    env = make_run_env(RunConfig.from_dict(config))
    try:
        while True:
            message = conn.recv()
            if message[0] == "close":
                break
            _, step, actor_bytes, trace_path = message
            try:
                actor = torch.load(io.BytesIO(actor_bytes), weights_only=False)
                result = evaluate_traced(actor, env, seeds, step, trace_path)
                conn.send(("done", result.to_dict()))
            except Exception:  # the parent raises it, with the child's traceback
                conn.send(("error", f"evaluation at step {step} failed in the evaluation worker:\n"
                                    f"{traceback.format_exc()}"))
    except EOFError:
        pass
    finally:
        env.close()


class EvaluationWorker:
    """A child process that evaluates actors on the run's env and seeds, in the order they are submitted.

    ``submit`` returns at once; ``results`` hands back the finished ``(Evaluation, actor)`` pairs, oldest
    first, and with ``wait`` blocks until every submitted one is done. A failure in the child is raised here as
    ``RuntimeError`` with its traceback.
    """

    def __init__(self, config: RunConfig, seeds: list[int]) -> None:
        context = mp.get_context("spawn")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, config.to_dict(), list(seeds)), daemon=True)
        self._process.start()
        child.close()
        self._actors: deque[Actor] = deque()
        """The submitted actors whose results are not handed back yet, oldest first."""

    @property
    def pending(self) -> int:
        """Evaluations submitted and not yet handed back."""
        return len(self._actors)

    def submit(self, actor: Actor, step: int, trace_path: Path | None) -> None:
        """Evaluate ``actor`` (a copy the caller no longer changes) as the evaluation of ``step``."""
        buffer = io.BytesIO()
        torch.save(actor, buffer)
        self._conn.send(("evaluate", int(step), buffer.getvalue(), None if trace_path is None else str(trace_path)))
        self._actors.append(actor)

    def results(self, wait: bool = False) -> list[tuple[Evaluation, Actor]]:
        """The evaluations finished so far (every pending one with ``wait``) with their actors, in submission order."""
        done = []
        while self.pending and (wait or self._conn.poll()):
            try:
                kind, payload = self._conn.recv()
            except EOFError as error:
                raise RuntimeError(f"the evaluation worker (pid {self._process.pid}) exited with {self.pending} "
                                   f"evaluation(s) pending; exit code {self._process.exitcode}") from error
            actor = self._actors.popleft()
            if kind == "error":
                raise RuntimeError(payload)
            done.append((Evaluation(**payload), actor))
        return done

    def close(self) -> None:
        """Stop the child (an evaluation still running is dropped)."""
        try:
            self._conn.send(("close",))
        except (BrokenPipeError, OSError):
            pass
        self._process.join(timeout=5)
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(timeout=5)
        self._conn.close()
