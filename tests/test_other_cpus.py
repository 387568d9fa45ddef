"""Other CPUs, imitated on this one: numpy's and scipy's OpenBLAS picks its kernels by the CPU
(SSE3, SSE4.2, AVX2, AVX-512 ...), and each rounds differently. ``OPENBLAS_CORETYPE`` makes it
take the kernels of another core type, so the examples and the generated data are checked here
as a machine with that CPU would check them: ``generate --check`` must find the committed data
unchanged and every example must hold.

Only core types this CPU can run are asked for (the kernels use its instructions), and only
those whose kernels OpenBLAS really takes in place of its own pick (as it reports).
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
X86_CORES = (
    ("Prescott", "sse3"),
    ("Nehalem", "sse4_2"),
    ("Haswell", "avx2"),
    ("SkylakeX", "avx512f"),
)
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


def _env(core: str | None) -> dict[str, str]:
    # No PYTEST_ADDOPTS: the checks write no junit file of ours. The thread count stays.
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}
    env.pop("OPENBLAS_CORETYPE", None)
    env["OPENBLAS_VERBOSE"] = "2"
    if core:
        env["OPENBLAS_CORETYPE"] = core
    return env


def _taken(core: str | None) -> str:
    """The core type whose kernels OpenBLAS takes when asked for ``core`` (None: its own pick)."""
    probe = subprocess.run(
        [sys.executable, "-c", "import numpy"], env=_env(core), capture_output=True, text=True
    )
    took = re.search(r"^Core: (\w+)", probe.stdout + probe.stderr, re.M)
    return took.group(1) if took else ""


def _checks_as(core: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly",
         "-o", "addopts=", *CHECKS],
        cwd=ROOT, env=_env(core), capture_output=True, text=True, timeout=300,
    )  # fmt: skip


def test_examples_and_data_hold_with_the_kernels_of_other_cpus():
    """The rest of the suite runs them with the kernels OpenBLAS picks here; this, with every
    other core type this CPU runs."""
    own = _taken(None)
    others = {core: taken for core in _cores() if (taken := _taken(core)) and taken != own}
    if not own or not others:
        pytest.skip(f"OpenBLAS takes no kernels here but its own ({own or 'unknown'})")
    failures = []
    for core, taken in others.items():
        run = _checks_as(core)
        if run.returncode != 0:
            failures.append(f"with OpenBLAS's {core} kernels ({taken}):\n{run.stdout[-3000:]}")
    assert not failures, "\n".join(failures)
