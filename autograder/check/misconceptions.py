"""Named mistakes: what a typical mistake is called, and how a wrong answer is matched to one.

Each mistake is a :class:`Mistake`, defined once, in the exercise module that recognises it (or
in ``autograder/exercises/_common.py`` when several exercises share it); the exercise's
computation says what answer it leads to. A student's wrong value that fits that answer, and no
other mistake's, is said to come from it. The grader does this on every case
(:mod:`autograder.running.diagnose`); the self-check does it on the public cases, with answers
stored by the generator, and on the by-hand questions, with the exercise's numpy computation.

numpy only: the self-check imports this module in the student's kernel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .compare import Tol, as_array, is_verdict


@dataclass(frozen=True)
class Mistake:
    """A named mistake: ``key`` names it in results, ``short`` labels a case, ``message`` says
    what went wrong (one sentence), ``hint`` points the way without giving the answer.
    ``may_coincide``: some numbers cannot reveal it (its answer is right there), by design."""

    key: str
    short: str
    message: str
    hint: str
    may_coincide: bool = False

    @property
    def text(self) -> str:
        return f"{self.message} Hint: {self.hint}"


def close(got, expected, tol: Tol, *, same_nan: bool = False) -> bool:
    """Whether numeric ``got`` is within ``tol`` of ``expected`` (same shape, finite); a yes/no
    ``expected`` must be met exactly.

    ``same_nan``: a value that is not finite (NaN, an infinity) counts as close to the same one
    at the same place; for matching a student's result with a mistake's, which may be NaN where
    the mistake divides 0 by 0.
    """
    if is_verdict(expected) or is_verdict(got):
        return is_verdict(got) and is_verdict(expected) and bool(got) == bool(expected)
    arr, _ = as_array(got)
    if arr is None:
        return False
    exp = np.asarray(expected, dtype=float)
    if exp.ndim == 0 and arr.size == 1:
        arr = arr.reshape(())
    if arr.shape != exp.shape:
        return False
    finite = np.isfinite(arr) & np.isfinite(exp)
    if not np.all(finite):
        if not same_nan:
            return False
        both_nan = np.isnan(arr) & np.isnan(exp)
        if not np.all(finite | both_nan | (arr == exp)):
            return False
        arr, exp = arr[finite], exp[finite]
    err = np.abs(arr - exp)
    if tol.angle:
        err = np.abs((arr - exp + np.pi) % (2 * np.pi) - np.pi)
    return bool(np.all(err <= tol.atol + tol.rtol * np.abs(exp)))


def _fits(got, version, tol: Tol) -> bool:
    return close(got, version, tol, same_nan=True)


def component_mistakes(got: list, expected: list, wrongs: dict, tols: list[Tol]) -> list:
    """The mistake that explains each component of a result (None where none does).

    Parameters
    ----------
    got, expected : list
        The result and the reference, one entry per component (``theta, V, omega``; a
        one-component result is a list of one).
    wrongs : dict
        Mistake key -> list of versions, each a list of components (the result the mistake
        leads to).
    tols : list of Tol
        Tolerance per component.

    Returns
    -------
    list
        Per component a key or None. When a version of exactly one mistake fits the whole
        result, that mistake explains every wrong component: what else is wrong is its side
        effect (a heading off by pi flips a turn rate computed from it), not a second mistake.
        Otherwise a component counts for a mistake when it is wrong, a version of that mistake
        differs there from the reference and fits the student's value, and no other mistake's
        version fits it too.
    """
    wrong = [not close(g, e, tol) for g, e, tol in zip(got, expected, tols)]
    whole = [
        key
        for key, versions in wrongs.items()
        if any(all(_fits(g, w_i, tol) for g, w_i, tol in zip(got, w, tols)) for w in versions)
    ]
    if any(wrong) and len(whole) == 1:
        return [whole[0] if w else None for w in wrong]
    out = []
    for i, (g, e, tol) in enumerate(zip(got, expected, tols)):
        if not wrong[i]:
            out.append(None)
            continue
        fits = [
            key
            for key, versions in wrongs.items()
            if any(not close(w[i], e, tol) and _fits(g, w[i], tol) for w in versions)
        ]
        out.append(fits[0] if len(fits) == 1 else None)
    return out


def diagnose(got: list, expected: list, wrongs: dict, tols: list[Tol]) -> list[str]:
    """The mistakes that explain a wrong result (see :func:`component_mistakes`), in the order
    of ``wrongs``."""
    found = set(component_mistakes(got, expected, wrongs, tols))
    return [k for k in wrongs if k in found]


def diagnose_items(got: dict, expected: dict, wrongs: dict, tols: dict) -> dict:
    """:func:`component_mistakes` for entered values: ``{item name: key or None}``.

    ``wrongs`` maps a key to versions ``{item name: value}``; ``tols`` is per item.
    """
    names = list(expected)
    versions = {k: [[v[n] for n in names] for v in vs] for k, vs in wrongs.items()}
    keys = component_mistakes(
        [got.get(n) for n in names],
        [expected[n] for n in names],
        versions,
        [tols[n] for n in names],
    )
    return dict(zip(names, keys))


def summarise(per_case: list[list[str]]) -> list[str]:
    """Mistakes over a question's cases, the most frequent first (ties keep first seen)."""
    counts: dict[str, int] = {}
    for keys in per_case:
        for k in keys:
            counts[k] = counts.get(k, 0) + 1
    return sorted(counts, key=lambda k: -counts[k])


def named(key: str) -> Mistake:
    """The mistake called ``key``, from the exercises' registry."""
    from ..exercises import CATALOGUE  # imported here: the exercise modules import this one

    return CATALOGUE[key]


def lines(keys, indent: str = "  ") -> list[str]:
    """Report lines naming each mistake: ``Likely mistake: <message> Hint: <hint>``."""
    return [f"{indent}Likely mistake: {named(k).text}" for k in keys]
