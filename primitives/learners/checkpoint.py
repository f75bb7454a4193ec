"""Resumable checkpoints: ``RUN/checkpoints/step-<step>.pt`` plus the replay rows in ``checkpoints/replay/``.

A checkpoint holds the resolved config, the step and episode counters, the algorithm's state
(networks, targets, optimisers), the loop's bookkeeping, every random stream (python, numpy's
global one, torch, the loop's exploration stream, the replay sampling stream, the training env's
``np_random``) and the replay buffer's counters. The replay rows themselves are saved
incrementally: each checkpoint writes only the rows added since the previous one
(``replay/rows-<start>-<end>.npz``) and lists every chunk a resume must replay. Every file is
written to a temporary name and renamed into place, so a crash leaves the previous checkpoint
whole, and carries its SHA-256 beside it (``primitives.runs.checksum``). Loading refuses, with a
ValueError that names the file, the problem and the last good checkpoint, a checkpoint or replay
chunk that is damaged, unreadable, of another format, or written under another config; nothing
is overwritten then.
"""

from __future__ import annotations

import io
import random
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch

from primitives.learners.buffer import ReplayBuffer
from primitives.runs.checksum import is_intact, read_verified, remove_checksummed, write_checksummed
from primitives.runs.layout import RunLayout

CHECKPOINT_FORMAT = 1
_NAME = re.compile(r"step-(\d{9})\.pt")


def checkpoint_files(layout: RunLayout) -> list[tuple[int, Path]]:
    """``(step, path)`` of every checkpoint in the run, oldest first."""
    if not layout.checkpoints.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in layout.checkpoints.iterdir() if (m := _NAME.fullmatch(p.name))]
    return sorted(found)


def save_checkpoint(
    layout: RunLayout, payload: dict[str, Any], buffer: ReplayBuffer, chunks: list[str], keep: int
) -> list[str]:
    """Write the rows added since the last chunk, then ``payload`` as ``step-<payload["step"]>.pt``.

    Returns the chunk list including the new one. Only the ``keep`` newest checkpoints stay.
    """
    saved = int(chunks[-1].split("-")[2].split(".")[0]) if chunks else 0
    if buffer.added > saved:
        name = f"rows-{saved:09d}-{buffer.added:09d}.npz"
        data = io.BytesIO()
        np.savez(data, **buffer.rows(saved, buffer.added))
        write_checksummed(layout.checkpoints / "replay" / name, data.getvalue())
        chunks = [*chunks, name]
    blob = {"format": CHECKPOINT_FORMAT, **payload, "replay": {"state": buffer.state(), "chunks": chunks}}
    data = io.BytesIO()
    torch.save(blob, data)
    write_checksummed(layout.checkpoints / f"step-{int(payload['step']):09d}.pt", data.getvalue())
    for _, old in checkpoint_files(layout)[:-keep]:
        remove_checksummed(old)
    return chunks


def _read_blob(path: Path) -> dict[str, Any]:
    return torch.load(io.BytesIO(read_verified(path)), map_location="cpu", weights_only=True)


def read_source_networks(run_dir: str | Path) -> dict[str, Any]:
    """The networks (``TD3.state_dict``) of ``run_dir``'s newest checkpoint, for a warm start (``init_from``)."""
    files = checkpoint_files(RunLayout(Path(run_dir)))
    if not files:
        raise ValueError(f"init_from {str(run_dir)!r} holds no checkpoint; expected a TD3 or DDPG run directory")
    try:
        return _read_blob(files[-1][1])["algorithm"]
    except Exception as error:  # a corrupt or foreign file: say which and why
        raise ValueError(f"init_from: cannot read {files[-1][1]}: {error}") from None


def last_good_checkpoint(layout: RunLayout, before: int) -> str:
    """The newest checkpoint older than step ``before`` whose file and replay chunks are intact, as advice."""
    for step, path in reversed(checkpoint_files(layout)):
        if step >= before:
            continue
        try:
            chunks = _read_blob(path)["replay"]["chunks"]
        except Exception:  # damaged or unreadable: not a good one
            continue
        if all(is_intact(layout.checkpoints / "replay" / name) for name in chunks):
            return f"the last good checkpoint is {path.name}: move the newer ones away to resume from it"
    return "no older checkpoint is intact: move the checkpoints away to train the run again from its start"


def load_latest_checkpoint(layout: RunLayout, config: dict[str, Any]) -> dict[str, Any] | None:
    """The newest checkpoint, checked against the run's ``config`` (None when there is none)."""
    files = checkpoint_files(layout)
    if not files:
        return None
    step, path = files[-1]
    previous = f"{files[-2][1].name}" if len(files) > 1 else "the start of the run"
    advice = f"it was left as is; move it away to resume from {previous}"
    try:
        blob = _read_blob(path)
    except Exception as error:  # torch raises many types for a damaged file
        raise ValueError(
            f"checkpoint {path} is corrupt or unreadable ({error}); it was left as is; "
            f"{last_good_checkpoint(layout, step)}"
        ) from error
    if not isinstance(blob, dict) or blob.get("format") != CHECKPOINT_FORMAT:
        found = blob.get("format") if isinstance(blob, dict) else type(blob).__name__
        raise ValueError(f"checkpoint {path} has format {found!r}, expected {CHECKPOINT_FORMAT}; {advice}")
    if blob.get("config") != config:
        theirs = blob.get("config") or {}
        keys = sorted(k for k in set(config) | set(theirs) if config.get(k) != theirs.get(k))
        raise ValueError(
            f"checkpoint {path} was written under another config than {layout.config} (differs in {keys}); "
            f"restore the original config.json or start a new run; {advice}"
        )
    if blob.get("step") != step:
        raise ValueError(f"checkpoint {path} says step {blob.get('step')}, its name {step}; {advice}")
    return blob


def load_replay(layout: RunLayout, blob: dict[str, Any], buffer: ReplayBuffer) -> list[str]:
    """Refill ``buffer`` from the chunks ``blob`` lists and restore its counters; returns the chunk list."""
    chunks = list(blob["replay"]["chunks"])
    for name in chunks:
        path = layout.checkpoints / "replay" / name
        if not path.is_file():
            raise ValueError(f"replay chunk {path} that the checkpoint needs is missing; the run cannot resume from "
                             f"step {blob['step']}; {last_good_checkpoint(layout, int(blob['step']))}")
        try:
            with np.load(io.BytesIO(read_verified(path)), allow_pickle=False) as data:
                buffer.load_rows({key: data[key] for key in data.files})
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
            raise ValueError(
                f"replay chunk {path} is corrupt ({error}); the run cannot resume from step {blob['step']}; "
                f"{last_good_checkpoint(layout, int(blob['step']))}"
            ) from error
    buffer.load_state(blob["replay"]["state"])
    return chunks


def capture_rng(streams: dict[str, np.random.Generator]) -> dict[str, Any]:
    """The state of python's, numpy's global and torch's generators and of each named ``streams`` entry."""
    numpy_state = np.random.get_state(legacy=False)
    numpy_state["state"] = {**numpy_state["state"], "key": numpy_state["state"]["key"].tolist()}
    return {
        "python": random.getstate(),
        "numpy": numpy_state,
        "torch": torch.get_rng_state(),
        "streams": {name: g.bit_generator.state for name, g in streams.items()},
    }


def restore_rng(state: dict[str, Any], streams: dict[str, np.random.Generator]) -> None:
    """Put back what ``capture_rng`` saw."""
    random.setstate(state["python"])
    numpy_state = state["numpy"]
    key = np.array(numpy_state["state"]["key"], dtype=np.uint32)
    np.random.set_state({**numpy_state, "state": {**numpy_state["state"], "key": key}})
    torch.set_rng_state(state["torch"])
    for name, g in streams.items():
        g.bit_generator.state = state["streams"][name]
