"""PyBullet, imported and connected without its C-side banners ("pybullet build time", "argv[0]=")."""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def quiet_c_output():
    """Send file descriptors 1 and 2 to /dev/null for the duration (C-level prints included)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet_c_output():
    import pybullet
    import pybullet_data
    from pybullet_utils import bullet_client


def connect() -> bullet_client.BulletClient:
    """A new PyBullet client of its own in DIRECT mode (no GUI), quietly."""
    with quiet_c_output():
        client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    client.setAdditionalSearchPath(pybullet_data.getDataPath())
    return client


__all__ = ["connect", "pybullet", "quiet_c_output"]
