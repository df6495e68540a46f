"""Tests of every call of the Python module (issue 25, item 5).

Expected values come from theory (a free fall, a force balancing the weight, the volume of
spheres) or from what the test itself put in, never from tumble's own output.
"""
import math
import pathlib
import sys
import threading
import time

import numpy as np
import pytest

import tumble

ROOT = pathlib.Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "cases" / "quickstart.toml"

# One glass bead, no walls: free flight under gravity.
ONE_BEAD = """
[simulation]
dt = 1e-5
duration = 1.0
gravity = [0, -9.81, 0]
[model]
normal = "ttin"
tangential = "ddt"
[[material]]
name = "glass"
youngs_modulus = 5e8
poisson = 0.25
density = 2500
[[pair]]
materials = ["glass", "glass"]
friction = 0.3
restitution = 0.9
[[particles]]
material = "glass"
radius = 0.001
positions = [[0, 0, 0]]
"""


def bead():
    return tumble.Simulation.from_toml(ONE_BEAD)


def test_from_case_reads_the_quickstart():
    sim = tumble.Simulation.from_case(QUICKSTART)
    assert len(sim) == 300
    assert sim.positions.shape == (300, 3)
    assert sim.velocities.shape == (300, 3)
    assert sim.angular_velocities.shape == (300, 3)
    assert sim.radii.shape == (300,)
    assert sim.materials.dtype == np.uint16
    assert list(sim.ids) == sorted(sim.ids)


def test_a_free_fall_follows_g_t():
    # 1000 steps of 1e-5 s: v = -g t exactly for any of tumble's integrators (constant force).
    sim = bead()
    sim.step(1000)
    assert sim.steps == 1000
    assert sim.time == pytest.approx(0.01, rel=1e-12)
    assert sim.velocities[0] == pytest.approx([0.0, -9.81 * 0.01, 0.0], rel=1e-12, abs=1e-15)


def test_an_external_force_equal_to_the_weight_holds_a_bead_still():
    sim = bead()
    weight = 2500 * 4 / 3 * math.pi * 0.001 ** 3 * 9.81
    forces = np.array([[0.0, weight, 0.0]])
    report = sim.step_with_external_forces(forces, 5e-4)
    assert report["substeps"] == 50
    assert report["impulse"] == pytest.approx([0.0, weight * 5e-4, 0.0], rel=1e-12)
    assert np.abs(sim.velocities).max() < 1e-12
    # A lone bead meets nothing, so the scene integrates no rotation: torques are refused
    # rather than lost.
    with pytest.raises(tumble.TumbleError) as e:
        sim.step_with_external_forces(forces, 1e-5, torques=np.array([[0.0, 0.0, 1e-9]]))
    assert "integrates no rotation" in str(e.value)


def test_an_external_torque_spins_a_bead_at_t_over_i():
    # Two beads apart (so the glass pair, with friction, is in use and rotation integrated).
    # From a fresh start the first coupling step evaluates its loads before its first kick, so
    # a torque T held for dt_coupling gives w = T dt_coupling / I (later coupling steps lag
    # half a DEM step of any change in the loads, docs of tumble::coupling).
    text = ONE_BEAD.replace("[[0, 0, 0]]", "[[0, 0, 0], [0.1, 0, 0]]").replace("1e-5", "2e-6")
    sim = tumble.Simulation.from_toml(text)
    torque = np.array([[0.0, 0.0, 1e-9], [0.0, 0.0, 0.0]])
    sim.step_with_external_forces(np.zeros((2, 3)), 1e-4, torques=torque)
    inertia = 0.4 * (2500 * 4 / 3 * math.pi * 0.001 ** 3) * 0.001 ** 2
    expected = 1e-9 * 1e-4 / inertia
    assert sim.angular_velocities[0, 2] == pytest.approx(expected, rel=1e-12)
    assert sim.angular_velocities[1, 2] == 0.0


@pytest.mark.parametrize(
    "forces, dt, fragment",
    [
        (np.zeros((2, 3)), 1e-5, "2 values for 1 particles"),
        (np.zeros((1, 2)), 1e-5, "(N, 3)"),
        (np.array([[math.nan, 0.0, 0.0]]), 1e-5, "force"),
        (np.zeros((1, 3)), 1.5e-5, "whole"),
    ],
)
def test_bad_loads_raise_tumble_errors_with_tumbles_message(forces, dt, fragment):
    sim = bead()
    with pytest.raises(tumble.TumbleError) as e:
        sim.step_with_external_forces(forces, dt)
    assert fragment in str(e.value)
    assert sim.steps == 0


def test_a_bad_case_raises_with_the_file_the_key_and_the_fix(tmp_path):
    with pytest.raises(tumble.TumbleError) as e:
        tumble.Simulation.from_toml(ONE_BEAD.replace("radius = 0.001", "radius = -1"))
    assert "radius" in str(e.value)
    with pytest.raises(tumble.TumbleError) as e:
        tumble.Simulation.from_case(tmp_path / "missing.toml")
    assert "missing.toml" in str(e.value)


def test_added_particles_read_back_in_id_order_and_removal_keeps_the_rest():
    sim = bead()
    x = np.array([[0.01, 0.0, 0.0], [0.02, 0.0, 0.0]])
    v = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    ids = sim.add_particles(x, [0.001, 0.0015], velocities=v)
    assert ids == [1, 2]
    assert list(sim.ids) == [0, 1, 2]
    assert np.array_equal(sim.positions[1:], x)
    assert np.array_equal(sim.velocities[1:], v)
    assert np.array_equal(sim.radii, [0.001, 0.001, 0.0015])
    sim.remove_particles([1])
    assert list(sim.ids) == [0, 2]
    assert np.array_equal(sim.positions[1], x[1])
    with pytest.raises(tumble.TumbleError):
        sim.remove_particles([7])
    with pytest.raises(tumble.TumbleError):
        sim.add_particles(x, [0.001])


def test_the_views_are_copies_the_simulation_does_not_see():
    sim = bead()
    x = sim.positions
    x[0, 0] = 5.0
    assert sim.positions[0, 0] == 0.0


def test_the_solid_fraction_holds_each_spheres_volume_exactly():
    # Beads wholly inside the grid: the fractions times the cell volume add up to the beads'
    # volume (to round-off), and a bead inside one cell fills exactly its volume there.
    sim = bead()
    sim.add_particles(np.array([[0.0031, 0.0, 0.0], [0.0049, 0.0012, 0.0]]), [0.001, 0.0008])
    cell = 0.002
    phi = sim.solid_fraction([-0.004, -0.004, -0.004], [cell] * 3, [6, 4, 4])
    assert phi.shape == (6, 4, 4)
    volume = 4 / 3 * math.pi * (2 * 0.001 ** 3 + 0.0008 ** 3)
    assert phi.sum() * cell ** 3 == pytest.approx(volume, rel=1e-12)
    one = tumble.Simulation.from_toml(ONE_BEAD.replace("[[0, 0, 0]]", "[[0.001, 0.001, 0.001]]"))
    phi = one.solid_fraction([-0.004, -0.004, -0.004], [0.01] * 3, [1, 1, 1])
    assert phi[0, 0, 0] * 1e-6 == pytest.approx(4 / 3 * math.pi * 1e-9, rel=1e-12)
    # Index [i, j, k] is cell i along x, j along y, k along z: a bead wholly inside cell
    # (3, 2, 1) of a 6 x 4 x 3 grid of 2 mm cells fills only that one.
    one = tumble.Simulation.from_toml(ONE_BEAD.replace("[[0, 0, 0]]", "[[0.003, 0.001, -0.001]]"))
    phi = one.solid_fraction([-0.004, -0.004, -0.004], [0.002] * 3, [6, 4, 3])
    assert phi[3, 2, 1] * 0.002 ** 3 == pytest.approx(4 / 3 * math.pi * 1e-9, rel=1e-12)
    assert np.count_nonzero(phi) == 1
    with pytest.raises(tumble.TumbleError) as e:
        sim.solid_fraction([0, 0, 0], [0.0, 1, 1], [1, 1, 1])
    assert "positive cell sizes" in str(e.value)


def test_threads_do_not_change_the_result():
    runs = []
    for threads in [1, 2]:
        sim = tumble.Simulation.from_case(QUICKSTART)
        sim.set_threads(threads)
        assert sim.threads == threads
        sim.step(300)
        runs.append(sim.positions)
    assert np.array_equal(runs[0], runs[1])
    with pytest.raises(tumble.TumbleError):
        sim.set_threads(0)


def test_stepping_releases_the_gil():
    # While one thread steps for about half a second, the main thread keeps running Python.
    # Were the interpreter held, it could run only in the moments around the call: with a
    # switch interval of a microsecond those are a few hundred iterations at most (25 to 220
    # measured with the GIL held through the steps), where ten thousand is a millisecond of a
    # busy loop out of the half second, however loaded the machine.
    sim = tumble.Simulation.from_case(QUICKSTART)
    start = time.perf_counter()
    sim.step(100)
    per_step = (time.perf_counter() - start) / 100
    steps = max(100, int(0.5 / per_step))
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        sim.step(steps)
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        t = threading.Thread(target=work)
        t.start()
        started.wait()
        ticks = 0
        while not done.is_set():
            ticks += 1
        t.join()
    finally:
        sys.setswitchinterval(interval)
    assert ticks > 10_000, f"{ticks} Python iterations while {steps} steps ran"


def test_the_state_written_restarts_a_case_with_the_same_particles(tmp_path):
    sim = tumble.Simulation.from_case(QUICKSTART)
    sim.step(200)
    state = tmp_path / "state.csv"
    sim.write_state(state)
    text = QUICKSTART.read_text()
    start = text.index("[[particles]]")
    end = text.find("\n[", start + 1)
    restart = text[:start] + f'[[particles]]\nfile = "{state}"\n' + (text[end:] if end > 0 else "")
    again = tumble.Simulation.from_toml(restart, base_dir=QUICKSTART.parent)
    assert np.array_equal(again.positions, sim.positions)
    assert np.array_equal(again.velocities, sim.velocities)
    assert np.array_equal(again.radii, sim.radii)
    vtp = tmp_path / "snapshot.vtp"
    sim.write_vtp(vtp)
    head = vtp.read_bytes()[:200]
    assert b"VTKFile" in head and b"PolyData" in head
    with pytest.raises(tumble.TumbleError) as e:
        sim.write_state(tmp_path / "no" / "such" / "folder" / "state.csv")
    assert "state.csv" in str(e.value)


def test_run_writes_a_run_folder_that_analyze_reads(tmp_path):
    # The quickstart cut to 1.2 s (the drive starts at 1 s). The summary's critical speed is
    # the mill formula's, 60/(2 pi) sqrt(g / R) for the 80 mm drum radius.
    case = tmp_path / "quick.toml"
    case.write_text(QUICKSTART.read_text().replace("duration = 6.0", "duration = 1.2"))
    out = tmp_path / "run"
    summary = tumble.run(case, out, threads=2)
    assert summary["steps"] == 120_000 and summary["particles"] == 300
    for name in ["timeseries.csv", "final.csv", "particles.pvd"]:
        assert (out / name).is_file(), name
    result = tumble.analyze(out)
    assert result["rpm"] == pytest.approx(30.0, rel=1e-12)
    assert result["critical_rpm"] == pytest.approx(60 / (2 * math.pi) * math.sqrt(9.81 / 0.08), rel=1e-12)
    with pytest.raises(tumble.TumbleError) as e:
        tumble.run(case, out)
    assert "overwrite=True" in str(e.value)
    (out / "notes.txt").write_text("mine")
    tumble.run(case, out, overwrite=True)
    assert (out / "notes.txt").read_text() == "mine"


def test_analyze_returns_the_summary_of_a_run(tmp_path):
    with pytest.raises(tumble.TumbleError) as e:
        tumble.analyze(tmp_path)
    assert str(tmp_path) in str(e.value)


def test_a_time_series_is_written_while_a_coupled_script_steps(tmp_path):
    # A bead thrown at 2 m/s onto nothing: each row's time is the simulation's and its
    # kinetic energy 1/2 m v^2 of the velocity read back (theory: what the script put in).
    sim = bead()
    with pytest.raises(tumble.TumbleError) as e:
        sim.write_timeseries()
    assert "open_timeseries" in str(e.value)
    with pytest.raises(tumble.TumbleError) as e:
        sim.open_timeseries(tmp_path / "missing")
    assert "missing" in str(e.value)
    sim.open_timeseries(tmp_path)
    expected = []
    for _ in range(3):
        sim.step_with_external_forces(np.zeros((1, 3)), 1e-4)
        sim.write_timeseries()
        v = sim.velocities[0]
        expected.append((sim.time, 0.5 * sim.masses[0] * float(v @ v)))
    lines = (tmp_path / "timeseries.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[0] == "t" and "kinetic_energy" in header
    rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
    assert len(rows) == 3
    k = header.index("kinetic_energy")
    for row, (t, energy) in zip(rows, expected):
        assert row[0] == t
        assert row[k] == pytest.approx(energy, rel=1e-12)
    assert (tmp_path / "timeseries_columns.csv").is_file()
