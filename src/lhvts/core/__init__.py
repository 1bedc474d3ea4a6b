"""The compiled engine: flat arrays in, flat arrays out, no I/O.

Model order of one right-hand-side call (``dynamics.evaluate``): environment (Earth, gravity,
atmosphere, wind) -> propulsion and mass -> aerodynamics -> the dynamic model of the phase.
"""
