"""The study behind benchmarks/report.py: gather runs, test transfer, compute statistics, write tables."""
