"""lhvts: low-order hypersonic vehicle trajectory simulator (2-DoF, equatorial plane)."""

__version__ = "0.1.0"

__all__ = ["__version__", "simulate", "load_mission"]


def __getattr__(name):  # lazy: `import lhvts` stays light
    if name == "simulate":
        from lhvts.flight import simulate
        return simulate
    if name == "load_mission":
        from lhvts.io.mission import load_mission
        return load_mission
    raise AttributeError(name)
