"""Checksummed files: ``FILE`` beside ``FILE.sha256``, so that a resume never goes on from damaged state.

Checkpoints and replay chunks are written with ``write_checksummed`` and read back with
``read_verified``: a file whose bytes no longer match its recorded SHA-256 (a flipped byte, a
truncation) raises ``ChecksumError``. A file without a ``.sha256`` beside it (written before
checksums, or by a write killed between the two renames) is read unverified.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from primitives.atomic import atomic_write_bytes, atomic_write_text

SUFFIX = ".sha256"


class ChecksumError(ValueError):
    """A file's bytes do not match its recorded checksum."""


def checksum_path(path: str | Path) -> Path:
    """Where ``path``'s checksum is kept."""
    path = Path(path)
    return path.with_name(path.name + SUFFIX)


def write_checksummed(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` and its SHA-256 beside it, each atomically."""
    atomic_write_bytes(path, data)
    atomic_write_text(checksum_path(path), hashlib.sha256(data).hexdigest() + "\n")


def read_verified(path: str | Path) -> bytes:
    """``path``'s bytes, checked against its recorded SHA-256 when it has one."""
    path = Path(path)
    data = path.read_bytes()
    recorded = checksum_path(path)
    if recorded.is_file():
        expected = recorded.read_text(encoding="ascii").strip()
        found = hashlib.sha256(data).hexdigest()
        if found != expected:
            raise ChecksumError(f"{path} is damaged: its SHA-256 is {found[:12]}..., recorded {expected[:12]}...")
    return data


def is_intact(path: str | Path) -> bool:
    """Whether ``path`` exists and matches its recorded checksum (or has none)."""
    try:
        read_verified(path)
    except (OSError, ChecksumError):
        return False
    return True


def remove_checksummed(path: str | Path) -> None:
    """Delete ``path`` and its checksum."""
    Path(path).unlink(missing_ok=True)
    checksum_path(path).unlink(missing_ok=True)
