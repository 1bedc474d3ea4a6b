"""The Illinois update of a bracketed root search: the event location (``integrate.events``)
and the flight-path hold's alpha solve (``fpa``) share it."""

from __future__ import annotations

from lhvts.core import jit



@jit.inline
def illinois(a_, b_, ga, gb, side, c_, gc):
    """One Illinois update of the bracket [a_, b_] (g(a_) = ga < 0 <= gb = g(b_)) with the trial
    c_, g(c_) = gc: the new (a_, b_, ga, gb, side)."""
    if gc >= 0.0:
        b_ = c_
        gb = gc
        if side == 1:
            ga *= 0.5
        side = 1
    else:
        a_ = c_
        ga = gc
        if side == -1:
            gb *= 0.5
        side = -1
    return a_, b_, ga, gb, side
