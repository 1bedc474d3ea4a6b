"""The compiled flight: fixed-step RK4 (the paper's method) or an adaptive Dormand-Prince 5(4),
both with exact breakpoints and located state events, through the one right-hand side
``lhvts.core.dynamics.evaluate``.

- ``steppers``: one step of each method, and the paper's Eq. 10;
- ``events``: event functions, arming, location of crossings on the integrator's own step;
- ``actions``: what a firing event does;
- ``observer``: output samples and the summary built from them;
- ``loop``: ``fly`` (one flight) and ``fly_batch`` (many, ``prange`` over flights).
"""

from lhvts.core.integrate.loop import fly, fly_batch

__all__ = ["fly", "fly_batch"]
