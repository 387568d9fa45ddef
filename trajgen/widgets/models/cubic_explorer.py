"""Model of the cubic explorer (chapter 2): four boundary conditions and T -> the cubic."""

from __future__ import annotations

import numpy as np

from ...polynomial import boundary_matrix, cubic_coeffs, poly_eval

#: Below this horizon [s] the figure explains instead of plotting enormous accelerations.
T_MIN = 0.05


def cubic_explorer_frame(x0=0.0, xdot0=1.0, xf=4.0, xdotf=0.0, T=2.0, n=201) -> dict:
    """One frame: the matrix system, its solution and x(t), xdot(t) sampled on [0, T].

    Returns
    -------
    dict
        ``t, x, xdot`` (arrays, shape (n,)), ``coeffs`` (4,), ``M`` (4, 4), ``b`` (4,),
        ``message`` (str, empty when all is well).
    """
    if not T > T_MIN:
        return {
            "t": np.array([]),
            "x": np.array([]),
            "xdot": np.array([]),
            "coeffs": np.full(4, np.nan),
            "M": None,
            "b": None,
            "message": f"T = {T:g} s is too short: choose a horizon above {T_MIN:g} s "
            "(as T -> 0 the velocity must jump and the coefficients blow up).",
        }
    a = cubic_coeffs(x0, xdot0, xf, xdotf, T)
    t = np.linspace(0.0, T, n)
    return {
        "t": t,
        "x": poly_eval(a, t),
        "xdot": poly_eval(a, t, 1),
        "coeffs": a,
        "M": boundary_matrix(2, 2, T),
        "b": np.array([x0, xdot0, xf, xdotf], dtype=float),
        "message": "",
    }
