"""The training env, stepped either in this process or in a child process while the update runs.

The loop starts an env step (``step_async``), runs its update, then collects the step
(``step_wait``). ``LocalEnv`` steps inside ``step_wait``; ``SubprocessEnv`` hands the action to a
child process at once, so the physics runs on another core during the update. Both give the same
transitions (the update never depends on the step in flight), so the choice is not part of a run's
config.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from typing import Any

import gymnasium as gym
import numpy as np

from primitives.learners.config import RunConfig
from primitives.registry import get_spec

StepResult = tuple[np.ndarray, float, bool, bool, dict[str, Any]]
"""``(obs, reward, terminated, truncated, info)``, gymnasium's ``step`` result."""


def make_run_env(config: RunConfig) -> gym.Env:
    """The primitive's env in the run's world, with the run's time limit."""
    return get_spec(config.primitive).make(config.world, config.max_episode_steps, **config.env_kwargs)


def _info(info: dict[str, Any]) -> dict[str, Any]:
    return {"goal_reached": bool(info.get("goal_reached", False)), "collided": bool(info.get("collided", False))}


class LocalEnv:
    """The run's env in this process."""

    def __init__(self, config: RunConfig) -> None:
        self.env = make_run_env(config)
        self._action: np.ndarray | None = None

    def reset(self, seed: int | None) -> np.ndarray:
        """Start an episode (``seed`` only for the run's first); returns its first observation."""
        return self.env.reset(seed=seed)[0]

    def step_async(self, action: np.ndarray) -> None:
        """Begin a step with ``action``."""
        self._action = action

    def step_wait(self) -> StepResult:
        """Finish the step begun by ``step_async``."""
        obs, reward, terminated, truncated, info = self.env.step(self._action)
        return obs, float(reward), bool(terminated), bool(truncated), _info(info)

    def rng_state(self) -> dict[str, Any]:
        """The env's ``np_random`` state."""
        return self.env.unwrapped.np_random.bit_generator.state

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Restore the env's ``np_random`` state."""
        self.env.unwrapped.np_random.bit_generator.state = state

    def close(self) -> None:
        """Release the env."""
        self.env.close()


def _serve(conn, parent_end, local: type, config: dict[str, Any]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and closes the pipe
    parent_end.close()  # so that the parent's exit, however it happens, ends ``recv`` with EOFError
    worker = local(RunConfig.from_dict(config))
    try:
        while True:
            command, args = conn.recv()
            if command == "close":
                break
            if command == "step":
                worker.step_async(args)
                conn.send(worker.step_wait())
            else:
                conn.send(getattr(worker, command)(*args))
    except EOFError:
        pass
    finally:
        worker.close()


class ChildWorker:
    """A ``local`` worker (``LocalEnv``, ``LocalFleet``) built and driven in a forked child process (no torch there).

    ``step_async`` sends the action(s) at once and ``step_wait`` receives the result; every other method is a
    round trip (``_call``).
    """

    def __init__(self, local: type, config: RunConfig) -> None:
        context = mp.get_context("fork")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, self._conn, local, config.to_dict()), daemon=True)
        self._process.start()
        child.close()

    def _call(self, command: str, *args: Any) -> Any:
        self._conn.send((command, args))
        return self._conn.recv()

    def step_async(self, action: np.ndarray) -> None:
        """Send the action(s); the child steps while this process goes on."""
        self._conn.send(("step", action))

    def step_wait(self) -> Any:
        """The result of the step sent by ``step_async``."""
        return self._conn.recv()

    def close(self) -> None:
        """Stop the child."""
        try:
            self._conn.send(("close", None))
        except (BrokenPipeError, OSError):
            pass
        self._process.join(timeout=5)
        if self._process.is_alive():
            self._process.terminate()
        self._conn.close()


class SubprocessEnv(ChildWorker):
    """The run's env in a forked child process (it builds its own env; it runs no torch)."""

    def __init__(self, config: RunConfig) -> None:
        super().__init__(LocalEnv, config)

    def reset(self, seed: int | None) -> np.ndarray:
        """Start an episode (``seed`` only for the run's first); returns its first observation."""
        return self._call("reset", seed)

    def rng_state(self) -> dict[str, Any]:
        """The env's ``np_random`` state."""
        return self._call("rng_state")

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Restore the env's ``np_random`` state."""
        self._call("set_rng_state", state)
