import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

BENCHMARKS = Path(__file__).parents[2] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))  # benchmarks/ is scripts, not a package: its tests import them by name


@pytest.fixture(scope="session")
def report():
    """The study behind ``benchmarks/report.py`` (``benchmarks/study``): its modules' names in one namespace."""
    from study import gather, stats, transfer

    return SimpleNamespace(**{**vars(gather), **vars(transfer), **vars(stats)})
