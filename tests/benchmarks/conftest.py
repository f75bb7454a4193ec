import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

BENCHMARKS = Path(__file__).parents[2] / "benchmarks"


@pytest.fixture(scope="session")
def report():
    """The study behind ``benchmarks/report.py`` (``benchmarks/study``): its modules' names in one namespace."""
    sys.path.insert(0, str(BENCHMARKS))  # benchmarks/ is scripts, not a package; its scripts import study
    from study import gather, stats, transfer

    return SimpleNamespace(**{**vars(gather), **vars(transfer), **vars(stats)})
