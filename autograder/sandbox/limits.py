"""The limits of one grading, and the words reports use for them."""

from __future__ import annotations

from dataclasses import dataclass

#: What each limit is called in reports; ``{}`` takes the limit's value from :class:`Limits`.
LIMIT_TEXT = {
    "cell_time": "the time limit per cell ({cell:g} s)",
    "notebook_time": "the time limit for the whole notebook ({notebook:g} s)",
    "memory": "the memory limit ({memory} MB)",
    "processes": "the process limit ({processes} processes and threads)",
    "output": "the output limit ({output} MB printed by one cell)",
    "disk": "the disk limit ({disk} MB written)",
}


@dataclass
class Limits:
    """Limits of one grading.

    Parameters
    ----------
    cell : float
        Time per student cell [s]; the cell is interrupted, and the kernel replaced if it does not
        answer within ``probe`` seconds.
    case : float
        Time per call of a student function [s].
    probe : float
        Time a kernel gets to answer after an interrupt [s].
    notebook : float
        Time for the whole notebook, every re-run included [s].
    memory : int
        Address space per kernel process, and total resident memory of the sandbox [MB].
    processes : int
        Processes and threads the sandbox may have at once (the kernel alone uses about 15).
    output : int
        Output one cell may print [MB] before the kernel is stopped.
    disk : int
        Bytes the sandbox may write [MB], also the largest file.
    kept_output : int
        Characters of a cell's printed output kept for the report.
    """

    cell: float = 30.0
    case: float = 10.0
    probe: float = 5.0
    notebook: float = 300.0
    memory: int = 2048
    processes: int = 64
    output: int = 10
    disk: int = 200
    kept_output: int = 20_000

    def describe(self, limit: str, seconds: float | None = None) -> str:
        """Words for ``limit`` (a key of :data:`LIMIT_TEXT`) with its value; ``seconds``: the
        time a cell had when its question allows it more than :attr:`cell`."""
        if limit == "cell_time" and seconds is not None and seconds != self.cell:
            return f"the time limit of this cell ({seconds:g} s)"
        return LIMIT_TEXT[limit].format(**vars(self))

    def for_question(self, factor: float) -> tuple[float, float]:
        """Time for the answer cell and for each call [s] of a question that may take ``factor``
        times the usual (:attr:`autograder.authoring.spec.FunctionQuestion.time_factor`)."""
        return self.cell * factor, self.case * factor
