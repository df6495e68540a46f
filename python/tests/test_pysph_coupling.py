"""The two-way coupling with PySPH (issue 25, item 3) at CI size: checks (a)-(c) of
examples/python/pysph_coupling.py, whose docstrings state each tolerance and its reason.

Expected values come from theory: rho_f V g with the SPH lattice's gradient factor (a lattice
sum written in the example, apart from PySPH), the Schiller-Naumann terminal speed (bisection
of the force balance), and the momentum budget (gravity and the walls' impulses, the walls'
measured by an equation of their own).

PySPH must be installed (docs/coupling.md has the recipe; .ci/run follows it): without it this
module fails to import, loudly, rather than skipping.
"""
import importlib.util
import pathlib

import pytest

try:
    import pysph  # noqa: F401
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "PySPH is needed for the coupled checks (issue 25): install it as docs/coupling.md "
        "says ('Coupled with PySPH'), or run .ci/run, which does"
    ) from e

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location(
    "pysph_coupling", ROOT / "examples" / "python" / "pysph_coupling.py")
coupling = importlib.util.module_from_spec(spec)
spec.loader.exec_module(coupling)


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    # CI size: (a) 60 ms (50 ms after the start-up acoustics), (b) 80 ms, eight relaxation
    # times of the sphere and a 20 ms window, (c) 30 ms, through the spheres' landing.
    return coupling.run_checks(tmp_path_factory.mktemp("pysph"), durations=(0.06, 0.08, 0.03))


def test_closed_forms_written_apart():
    # The Stokes limit of the balance (Re -> 0) and the lattice factor's continuum limit.
    t = coupling.Tank(mu=1e4)  # Re 8e-12: the correction 0.15 Re^0.687 is 4e-9
    stokes = (t.rho_p - t.rho_f) * 9.81 * t.d_p ** 2 / (18 * t.mu)
    assert coupling.terminal_velocity(t) == pytest.approx(stokes, rel=1e-6)
    assert coupling.lattice_gradient_factor(3.0) == pytest.approx(1.0, abs=1e-3)


def test_a_buoyancy_at_rest_is_rho_f_v_g(summary):
    a = summary["buoyancy"]
    assert a["passed"], a
    # The SPH fluid's own bias (lattice factor and compressibility) stays below 1%.
    assert abs(a["expected"][0] - 1) < 0.01


def test_b_terminal_slip_speed_follows_schiller_naumann(summary):
    b = summary["settling"]
    assert b["passed"], b
    # Within 1% of the closed form with the continuum's buoyancy rho_f V g.
    assert abs(b["error_closed"]) < 0.01, b


@pytest.mark.parametrize("case", ["hydrostatic", "settling", "thrown"])
def test_c_momentum_changes_only_by_gravity_and_walls(summary, case):
    m = summary["momentum"][case]
    assert m["passed"], m
    assert m["exchanged"] > 0
    if case != "settling":
        assert m["most_contacts"] > 0, "tumble's walls should take part in the budget"


def test_c_catches_a_coupling_that_keeps_the_reaction_from_the_fluid(tmp_path):
    # The negative control of (c): the same spheres with the fluid not feeling them. The
    # budget then misses the whole exchange, far outside the rounding bound.
    t = coupling.Tank(two_way=False)
    m = coupling.check_momentum(coupling.thrown(t, 0.003, tmp_path))
    assert not m["passed"]
    assert m["max_residual"] > 1e6 * m["max_bound"]
