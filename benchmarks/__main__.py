"""`python -m benchmarks [GROUP ...]`: run the benchmarks, print one table, write results.md."""

from __future__ import annotations

import importlib
import platform
import sys
import time
from pathlib import Path

GROUPS = ["figures", "minsnap", "grading", "book"]
OUT = Path(__file__).with_name("results.md")


def table(rows: list[dict]) -> str:
    lines = [
        "| group | measurement | value | baseline (same run) | speed-up (baseline / value) "
        "| target | met |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = "" if r["ratio"] is None else f"{r['ratio']:.2f}x"
        met = {True: "yes", False: "**no**", None: ""}[r["met"]]
        lines.append(
            f"| {r['group']} | {r['what']} | {r['value']} | {r['baseline']} | {ratio} "
            f"| {r['target']} | {met} |"
        )
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    groups = argv or GROUPS
    unknown = sorted(set(groups) - set(GROUPS))
    if unknown:
        print(f"unknown benchmark group(s) {unknown}; choose from {GROUPS}", file=sys.stderr)
        return 2
    rows = []
    start = time.perf_counter()
    for g in groups:
        print(f"[bench] {g} ...", flush=True)
        t0 = time.perf_counter()
        rows += importlib.import_module(f"benchmarks.{g}").run()
        print(f"[bench] {g} done in {time.perf_counter() - t0:.0f} s", flush=True)
    text = table(rows)
    header = (
        f"# Benchmark results\n\nMeasured by `make bench` on {platform.node()} "
        f"({platform.machine()}, Python {platform.python_version()}), "
        f"{time.strftime('%Y-%m-%d %H:%M')}, in {time.perf_counter() - start:.0f} s. "
        "Each baseline ran in the same process, side by side.\n\n"
    )
    OUT.write_text(header + text + "\n")
    print(text)
    print(f"\nwritten to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
