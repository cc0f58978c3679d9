"""Benchmarks of the project: `python -m benchmarks <command> [key=value ...]` (see `python -m benchmarks help`).

Every measurement prints a table and writes JSON (card, date, versions, commit) under `out=` (default
benchmarks/results/); `python -m benchmarks table` renders the committed JSON as benchmarks/RESULTS.md.
"""

from __future__ import annotations

import time

PROCESS_START = time.perf_counter()  # `throughput` times the start to the first env step from here
