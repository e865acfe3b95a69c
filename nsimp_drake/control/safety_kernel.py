"""The safety monitor's common case, compiled: every check of `control.safety` passes.

The monitor runs at every control step. In Python its test costs about as much as the law's
compiled tick (the box test of `SafetyBounds.clearly_inside`, the hand's position on the
plant's table and the distance, each a few numpy calls). Here it is one call, which answers
only "every check passes with room to spare"; any other step, a NaN included, goes to
`control.safety.first_trip`, which finds and describes the trip as before.
"""

from __future__ import annotations

import math

from numba import float64, njit

from nsimp_drake.control.rigid_body_kernel import (
    ANY_MATRIX as _MATRIX,
    ANY_VECTOR as _VECTOR,
    tree_position_of_E,
)

__all__ = ["clearly_safe"]


@njit((_MATRIX, _VECTOR, _VECTOR, _VECTOR, _VECTOR, _VECTOR, _VECTOR, float64), cache=True)
def clearly_safe(table, centre, half, x, tau, tau_ext, p_WE_desired, max_position_error_m):
    """True if [τ; q; q̇; τ_ext] lies in the box |· − centre| <= half (`SafetyBounds`' shrunk
    box; `tau_ext` empty when not checked) and the hand's position at q [rad], from the
    model's `table`, is within `max_position_error_m` [m] of `p_WE_desired` [m]. False
    otherwise, and on a NaN (every comparison with NaN is false). x is [q; q̇] (2n)."""
    n = tau.size
    for i in range(n):
        if not abs(tau[i] - centre[i]) <= half[i]:
            return False
    for i in range(2 * n):
        if not abs(x[i] - centre[n + i]) <= half[n + i]:
            return False
    for i in range(tau_ext.size):
        if not abs(tau_ext[i] - centre[3 * n + i]) <= half[3 * n + i]:
            return False
    p_WE = tree_position_of_E(table, x[:n])
    squared = 0.0
    for i in range(3):
        offset = p_WE_desired[i] - p_WE[i]
        squared += offset * offset
    return math.sqrt(squared) <= max_position_error_m
