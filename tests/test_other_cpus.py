"""Other CPUs, imitated on this one: numpy's and scipy's OpenBLAS picks its kernels by the CPU
(SSE3, AVX2, AVX-512 ...), and each rounds differently. ``OPENBLAS_CORETYPE`` makes it take the
kernels of another core type, so the examples and the generated data are checked here as a
machine with that CPU would check them: ``generate --check`` must find the committed data
unchanged and every example must hold.

Only core types this CPU can run are asked for (the kernels use its instructions), and the test
needs two that OpenBLAS really took, else it says why it cannot tell.
"""

from __future__ import annotations

import os
import platform
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow

#: OpenBLAS core types by the instruction set flag (/proc/cpuinfo) they need, oldest first.
X86_CORES = (("Prescott", "sse3"), ("Haswell", "avx2"), ("SkylakeX", "avx512f"))
#: What runs under each: the examples, and the data and exercises against the generator's.
CHECKS = [
    "tests/test_doctests.py",
    "tests/test_autograder_generate.py::test_committed_exercises_and_public_cases_are_what_the_generator_writes",
    "tests/test_autograder_generate.py::test_public_cases_data_matches_the_reference",
]


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    found = re.search(r"^flags\s*:\s*(.*)$", text, re.M)
    return set(found.group(1).split()) if found else set()


def _cores() -> list[str]:
    if platform.machine() not in ("x86_64", "AMD64"):
        return []
    flags = _cpu_flags()
    return [
        core for core, flag in X86_CORES if flag in flags or (flag == "sse3" and "pni" in flags)
    ]


def _run_as(core: str) -> tuple[str, subprocess.CompletedProcess]:
    """The core type OpenBLAS took when asked for ``core`` (as it reports), and the checks' run."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}  # no junit file
    env.update(OPENBLAS_CORETYPE=core, OPENBLAS_VERBOSE="2")
    probe = subprocess.run(
        [sys.executable, "-c", "import numpy"], env=env, capture_output=True, text=True
    )
    took = re.search(r"^Core: (\w+)", probe.stdout + probe.stderr, re.M)
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly",
         "-o", "addopts=", *CHECKS],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    return (took.group(1) if took else ""), run


def test_examples_and_data_hold_with_the_kernels_of_other_cpus():
    cores = _cores()
    if len(cores) < 2:
        pytest.skip(f"this CPU runs fewer than two of OpenBLAS's x86 core types ({cores})")
    taken, failures = set(), []
    for core in cores:
        used, run = _run_as(core)
        taken.add(used)
        if run.returncode != 0:
            failures.append(f"with OpenBLAS's {core} kernels ({used}):\n{run.stdout[-3000:]}")
    assert not failures, "\n".join(failures)
    taken.discard("")
    assert len(taken) >= 2, f"OpenBLAS took only {taken} of {cores}: the imitation did not work"
