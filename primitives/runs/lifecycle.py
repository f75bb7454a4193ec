"""What every trainer does around its own training: hold the run directory, keep its status, report.

TD3/DDPG (``OffPolicyTrainer``) and PPO (``PPOTrainer``) supply their steps and their state; this
module owns what is the same for both:

- ``RunLock``: one process per run directory. ``RUN/.lock`` holds an exclusive ``flock`` and the
  holder's PID; a second ``train --out D`` or ``train --resume D`` is refused with that PID.
- ``claim_new_run``: lock a directory for a new run, refusing one that already holds a run; a
  run whose set-up fails calls ``RunLock.abandon`` and leaves no directory behind.
- ``claim_run``: lock an existing run for ``--resume`` and remove the ``.*.tmp`` files that a
  killed write left behind.
- ``lifecycle``: around ``run()``: torch's thread count, SIGTERM as Ctrl-C, ``status.json``
  (running, interrupted, failed, finished) and the report (plots and ``training.rrd``).
- ``complete_finished_run``: a run killed after its status said "finished" but before its plots and
  recording were written gets them (``--resume`` calls it first).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Protocol

from primitives.atomic import check_writable
from primitives.runs.process import sigterm_as_interrupt, torch_threads
from primitives.runs.layout import RunLayout
from primitives.runs.status import read_status, write_status

LOCK_NAME = ".lock"
"""The lock file inside a run directory."""


class RunInUseError(RuntimeError):
    """Another process holds the run directory."""


class RunLock:
    """An exclusive, advisory lock on one run directory, held until ``release`` (or process exit)."""

    def __init__(self, root: str | Path) -> None:
        self.path = check_writable(root) / LOCK_NAME
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise RunInUseError(
                f"{self.path.parent} is in use by another training process (PID {holder}); wait for it to end "
                "or stop it, or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        self._fd: int | None = fd

    def release(self) -> None:
        """Give the directory back (idempotent)."""
        if self._fd is not None:
            os.ftruncate(self._fd, 0)
            os.close(self._fd)
            self._fd = None

    def abandon(self) -> None:
        """Release, delete the lock file, and remove the directory if nothing else is in it."""
        self.release()
        self.path.unlink(missing_ok=True)
        with contextlib.suppress(OSError):
            self.path.parent.rmdir()


def claim_new_run(layout: RunLayout) -> RunLock:
    """Lock ``layout.root`` for a new run; a directory that already holds one is refused."""
    lock = RunLock(layout.root)
    if layout.config.exists() or layout.status.exists():
        lock.release()
        raise FileExistsError(
            f"{layout.root} already holds a run; resume it with `primitives train --resume {layout.root}` "
            "or choose another --out"
        )
    return lock


def claim_run(layout: RunLayout) -> RunLock:
    """Lock an existing run for resuming and delete the temporary files of writes that were killed."""
    if not layout.root.is_dir():
        raise FileNotFoundError(f"{layout.root} is not a run directory")
    lock = RunLock(layout.root)
    for stale in layout.root.rglob(".*.tmp"):
        stale.unlink(missing_ok=True)
    return lock


class Trainer(Protocol):
    """What ``lifecycle`` needs of a trainer."""

    layout: RunLayout
    step: int
    checkpoint_step: int
    best: dict[str, Any] | None

    def write_report(self) -> None:
        """Plots and the Rerun recording of the run's metrics."""


@contextlib.contextmanager
def lifecycle(trainer: Trainer, threads: int) -> Iterator[None]:
    """Around a trainer's ``run``: status ``running``, then ``interrupted``, ``failed`` or ``finished``.

    Ctrl-C and SIGTERM end the block as ``KeyboardInterrupt`` with status ``interrupted`` at the
    last checkpoint; any other error gives ``failed``. The report is written in every case (an
    error writing it after an interrupt or failure is printed, not raised over the first).
    """
    layout = trainer.layout
    with torch_threads(threads), sigterm_as_interrupt():
        write_status(layout, "running", trainer.checkpoint_step)
        try:
            yield
        except KeyboardInterrupt:
            write_status(layout, "interrupted", trainer.checkpoint_step, interrupted_at=trainer.step)
            _report_quietly(trainer)
            raise
        except Exception as error:
            write_status(layout, "failed", trainer.checkpoint_step, failed_at=trainer.step, error=repr(error))
            _report_quietly(trainer)
            raise
        write_status(layout, "finished", trainer.step, best=trainer.best)
        trainer.write_report()


def _report_quietly(trainer: Trainer) -> None:
    try:
        trainer.write_report()
    except Exception as error:  # the interrupt or failure matters more than the plots
        print(f"could not write plots and recording: {error!r}", file=sys.stderr)


def report_is_missing(layout: RunLayout) -> bool:
    """Whether a run lacks its plots or its recording."""
    return not layout.recording.is_file() or not any(layout.plots.glob("*.png"))


def finish_report(layout: RunLayout) -> None:
    """Write a finished run's plots and recording from its metrics."""
    from primitives.runs.plots import write_plots
    from primitives.runs.recording import write_recording

    write_plots(layout)
    write_recording(layout)


def complete_finished_run(run_dir: str | Path) -> bool:
    """Write the plots and recording a finished run lacks (under its lock); True if it was such a run."""
    layout = RunLayout(run_dir)
    if not layout.status.is_file() or read_status(layout).get("state") != "finished" or not report_is_missing(layout):
        return False
    lock = RunLock(layout.root)
    try:
        finish_report(layout)
    finally:
        lock.release()
    return True
