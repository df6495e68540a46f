"""tumble: soft-sphere DEM for rotating drums and tumbling mills, driven from Python.

    import tumble
    sim = tumble.Simulation.from_case("cases/quickstart.toml")
    sim.step(1000)
    x = sim.positions          # (N, 3) float64, in the order of sim.ids

Arrays are in ascending particle id (the coupling order); see docs/python.md.
"""
from ._tumble import Simulation, TumbleError, analyze, run

__all__ = ["Simulation", "TumbleError", "analyze", "run"]
