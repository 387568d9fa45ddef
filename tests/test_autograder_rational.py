"""The exact rational references (:mod:`autograder.authoring.rational`) against the reference
implementation: two independent computations of every question that has one."""

from fractions import Fraction

import numpy as np
import pytest

from autograder.authoring import rational
from autograder.authoring.generate import magnitude
from autograder.exercises import EXERCISES

EXACT_QUESTIONS = [
    q for ex in EXERCISES.values() for q in ex.questions if getattr(q, "exact", None) is not None
]
EPS = np.finfo(float).eps


def test_the_rational_questions_have_exact_references():
    assert {q.qid for q in EXACT_QUESTIONS} == {"1.2", "1.3", "3.1", "3.2", "3.4"}


@pytest.mark.parametrize("q", EXACT_QUESTIONS, ids=lambda q: q.qid)
@pytest.mark.parametrize("seed", range(5))
def test_exact_and_float_references_agree_on_random_cases(q, seed):
    for case in [*q.public, *q.hidden(np.random.default_rng(seed))]:
        want = q.expected(case, exact=True)
        got = q.expected(case)
        # A float solve of these small, well-conditioned systems is off by a few hundred ulps of
        # the case's scale at most; a value that is 0 exactly may come out as such residue.
        scale = magnitude(case.args, want)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e3 * EPS * scale)


def test_exact_fits_meet_their_conditions_exactly():
    a = rational.cubic_coeffs(0, 0, 5, 0, 15)
    assert a == [0, 0, Fraction(1, 15), Fraction(-2, 675)]
    a = rational.quintic_coeffs(1.0, 0.0, 0.5, -1.0, 0.0, -0.5, 3.0)
    T = Fraction(3)
    x = sum(c * T**i for i, c in enumerate(a))
    xdd = sum(i * (i - 1) * c * T ** (i - 2) for i, c in enumerate(a) if i >= 2)
    assert (a[0], a[1], 2 * a[2], x, xdd) == (1, 0, Fraction(1, 2), -1, Fraction(-1, 2))
    assert rational.retime_coeffs([0, 1, 2, -0.75], 2) == [
        0,
        Fraction(1, 2),
        Fraction(1, 2),
        -0.75 / 8,
    ]
    assert rational.peak_speed(2, -4, 3) == 3 and rational.min_duration(1, -2, 2) == Fraction(9, 4)
    with pytest.raises(ValueError, match="`T` must be positive; got -1.0"):
        rational.cubic_coeffs(0, 0, 1, 0, -1)
