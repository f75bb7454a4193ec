import importlib.util
import sys
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def report():
    """``benchmarks/report.py`` as a module (``benchmarks/`` is scripts, not a package)."""
    spec = importlib.util.spec_from_file_location("report", Path(__file__).parents[2] / "benchmarks" / "report.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module
