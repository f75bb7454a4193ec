"""Shared helpers of the training-run tests: stop a run at a step, SIGTERM a `primitives train` process."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

CLI = [sys.executable, "-c", "import sys; from primitives.cli import main; sys.exit(main())"]
ENV = {**os.environ, "RERUN_ANALYTICS": "0"}


class StopAt:
    """A trainer callback that raises KeyboardInterrupt (Ctrl-C) once the run reaches ``step``."""

    def __init__(self, step: int) -> None:
        self.step = step

    def __call__(self, trainer) -> None:
        if trainer.step == self.step:
            raise KeyboardInterrupt


def sigterm_once_checkpointed(out: Path, flags: list[str], at_step: int) -> tuple[int, str]:
    """Run ``primitives train --out OUT FLAGS``, SIGTERM it once status.json says ``at_step``; (exit code, stderr)."""
    process = subprocess.Popen([*CLI, "train", "--out", str(out), *flags], env=ENV, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        status = json.loads((out / "status.json").read_text()) if (out / "status.json").is_file() else {}
        if status.get("step", 0) >= at_step:
            break
        time.sleep(0.1)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    return process.returncode, stderr
