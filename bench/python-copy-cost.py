"""Cost of reading particle arrays from the Python module (docs/python.md): 100,001 particles.

Usage: pip install ./python; python3 bench/python-copy-cost.py
"""
import sys, time, numpy as np, tumble
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parents[1] / 'python' / 'tests'))
from test_simulation import ONE_BEAD
text = ONE_BEAD.replace("1e-5", "2e-6")
sim = tumble.Simulation.from_toml(text)
n = 100_000
g = np.arange(n)
x = np.stack([(g % 50) * 0.003, ((g // 50) % 50) * 0.003, (g // 2500) * 0.003], axis=1) + 1.0
sim.add_particles(x, [0.001] * n)
sim.step(1)
def best(f, reps=7):
    ts = []
    for _ in range(reps):
        t = time.perf_counter(); f(); ts.append(time.perf_counter() - t)
    return min(ts), np.median(ts)
print("particles", len(sim))
for name in ["positions", "velocities", "angular_velocities", "radii", "masses", "ids", "materials"]:
    print(name, "min %.2f ms median %.2f ms" % tuple(1e3 * v for v in best(lambda: getattr(sim, name))))
print("step", "min %.2f ms median %.2f ms" % tuple(1e3 * v for v in best(lambda: sim.step(1))))
print("numpy copy of an (N,3) array", "min %.2f ms median %.2f ms" % tuple(1e3 * v for v in best(lambda: x.copy())))
