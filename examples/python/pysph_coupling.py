"""Two-way unresolved coupling of tumble with PySPH (issue 25, item 3).

Spheres (tumble) in a closed SPH water tank (PySPH's weakly compressible scheme, not written
here). Each SPH step:

1. the fluid velocity u_f, pressure p and density at each sphere are interpolated from the fluid
   particles with the SPH kernel as weight (a kernel-weighted linear least-squares fit, exact
   for linear fields, so a hydrostatic pressure gradient is recovered without the truncation
   error of the plain SPH gradient);
2. the sphere gets the Schiller-Naumann drag and the pressure-gradient force,

       F_d = 1/2 rho_f C_d(Re) A |u_s| u_s,   u_s = u_f - v_p,   Re = rho_f |u_s| d / mu,
       C_d = 24/Re (1 + 0.15 Re^0.687)        (Schiller & Naumann 1933, Re < 1000)
       F_p = -V grad p                         (buoyancy, rho_f V g in a fluid at rest)

   and tumble advances one SPH step with them held constant (`step_with_external_forces`);
3. the reaction -(F_d + F_p) is spread over the fluid particles with the normalised kernel
   weights w_j = V_j W_j / sum_k V_k W_k, so the fluid receives exactly what the sphere lost.

The walls' force on the fluid is measured by an equation (WallReaction) that evaluates, for
each wall particle, minus the pair terms PySPH's MomentumEquation and LaminarViscosity give the
fluid; with tumble's wall impulse this closes the momentum budget of check (c).

Checks (docs/coupling.md, "Coupled with PySPH"):
  (a) a sphere resting at mid-depth in a hydrostatic tank: buoyancy against rho_f V g;
  (b) one sphere settling: its terminal slip velocity against the Schiller-Naumann balance;
  (c) several spheres thrown about and landing on a floor: fluid plus particle momentum
      changes only by gravity and walls.

    python examples/python/pysph_coupling.py --out runs/pysph-coupling

needs `pip install ./python` and PySPH (see docs/coupling.md for the install recipe).
"""
import argparse
import csv
import dataclasses
import json
import math
import pathlib
import sys

import numpy as np

import tumble
from pysph.sph.equation import Equation

G = 9.81
OPTIONS = []  # extra PySPH command-line options, e.g. ["--openmp"]


@dataclasses.dataclass
class Tank:
    """The tank, the fluid and the spheres (SI units)."""

    dx: float = 0.002           # fluid particle spacing
    hdx: float = 1.3            # smoothing length over spacing
    width: float = 0.020        # inner width in x and y
    depth: float = 0.030        # water depth
    rho_f: float = 1000.0
    mu: float = 0.02            # dynamic viscosity: a water-glycerol mixture
    c0: float = 10.0            # artificial speed of sound, 10 sqrt(g H) and more
    alpha: float = 0.0          # no artificial viscosity: the physical one damps
    rho_p: float = 2500.0
    d_p: float = 0.001          # sphere diameter, below h (an unresolved coupling)
    dt: float = 6e-5            # SPH step, 0.23 h / c0; 60 tumble steps of 1e-6 s
    delta_sph: bool = True      # Marrone et al. (2011) density diffusion: less pressure noise
    spread_hdx: float = 1.95    # smoothing length over dx of the kernel spreading the reaction:
    #                             1.5 h, which cuts the sphere's own pressure gradient 3.4-fold
    two_way: bool = True        # False: the fluid does not feel the spheres (a diagnostic)

    @property
    def h(self):
        return self.hdx * self.dx

    @property
    def nu(self):
        return self.mu / self.rho_f


# --- closed forms (written apart from the coupling) -------------------------------------------

def schiller_naumann_cd(re):
    """C_d = 24/Re (1 + 0.15 Re^0.687), Schiller & Naumann (1933)."""
    return 24.0 / re * (1.0 + 0.15 * re ** 0.687)


def terminal_velocity(t: Tank, buoyancy=None):
    """The slip speed at which Schiller-Naumann drag balances the weight less the buoyancy
    (rho_f V g unless given):

        rho_p V g - buoyancy = 1/2 rho_f C_d(Re) (pi d^2/4) w^2.

    The drag grows monotonically with w and is at least Stokes drag, so bisection on
    [0, Stokes velocity] converges.
    """
    volume = math.pi * t.d_p ** 3 / 6
    if buoyancy is None:
        buoyancy = t.rho_f * volume * G
    net = t.rho_p * volume * G - buoyancy
    area = math.pi * t.d_p ** 2 / 4

    def excess(w):
        re = t.rho_f * w * t.d_p / t.mu
        return 0.5 * t.rho_f * schiller_naumann_cd(re) * area * w * w - net

    lo, hi = 1e-12, net / (3 * math.pi * t.mu * t.d_p)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


# --- the SPH kernel and the interpolation at a point -----------------------------------------

def cubic_spline(r, h):
    """The M4 cubic spline (Monaghan 1992) in 3D, support 2h: the weight of the fit."""
    q = r / h
    w = np.where(q < 1.0, 1.0 - 1.5 * q ** 2 + 0.75 * q ** 3,
                 np.where(q < 2.0, 0.25 * (2.0 - q) ** 3, 0.0))
    return w / (math.pi * h ** 3)


def fit_at(point, x, volume, values, h):
    """Kernel-weighted linear least squares about `point`: value and gradient of each column.

    Minimises sum_j V_j W_j (f_j - a - b . (x_j - point))^2; exact for linear fields.
    Returns (a, b) with a of shape (k,) and b of shape (k, 3), and the neighbours' weights.
    """
    r = x - point
    w = volume * cubic_spline(np.linalg.norm(r, axis=1), h)
    near = w > 0
    r, w, f = r[near], w[near], values[near]
    basis = np.hstack([np.ones((len(r), 1)), r])
    normal = basis.T @ (basis * w[:, None])
    coef = np.linalg.solve(normal, basis.T @ (f * w[:, None]))
    return coef[0], coef[1:].T, near, w


# --- PySPH equations written for the coupling ------------------------------------------------


class CouplingAcceleration(Equation):
    """Adds the spread reaction of the spheres (cau, cav, caw) to the fluid's acceleration."""

    def post_loop(self, d_idx, d_au, d_av, d_aw, d_cau, d_cav, d_caw):
        d_au[d_idx] += d_cau[d_idx]
        d_av[d_idx] += d_cav[d_idx]
        d_aw[d_idx] += d_caw[d_idx]

class WallReaction(Equation):
    """Force on a wall particle from the fluid: minus the pair terms that MomentumEquation
    (pressure, Monaghan viscosity) and LaminarViscosity give the fluid particle. Both are
    antisymmetric under exchange of the pair, so swapping dest and source gives the
    reaction with the same expressions times the wall particle's mass."""

    def __init__(self, dest, sources, c0, alpha, nu, eta=0.01):
        self.c0 = c0
        self.alpha = alpha
        self.nu = nu
        self.eta = eta
        super().__init__(dest, sources)

    def initialize(self, d_idx, d_fx, d_fy, d_fz):
        d_fx[d_idx] = 0.0
        d_fy[d_idx] = 0.0
        d_fz[d_idx] = 0.0

    def loop(self, d_idx, s_idx, d_m, s_m, d_rho, s_rho, d_p, s_p, d_cs, s_cs,
             d_fx, d_fy, d_fz, VIJ, XIJ, HIJ, R2IJ, RHOIJ1, EPS, DWIJ):
        vijdotxij = VIJ[0] * XIJ[0] + VIJ[1] * XIJ[1] + VIJ[2] * XIJ[2]
        piij = 0.0
        if vijdotxij < 0:
            cij = 0.5 * (d_cs[d_idx] + s_cs[s_idx])
            muij = (HIJ * vijdotxij) / (R2IJ + EPS)
            piij = -self.alpha * cij * muij * RHOIJ1
        tmp = (d_p[d_idx] / (d_rho[d_idx] * d_rho[d_idx]) +
               s_p[s_idx] / (s_rho[s_idx] * s_rho[s_idx]))
        fp = -d_m[d_idx] * s_m[s_idx] * (tmp + piij)
        fij = DWIJ[0] * XIJ[0] + DWIJ[1] * XIJ[1] + DWIJ[2] * XIJ[2]
        fv = (d_m[d_idx] * s_m[s_idx] * 4.0 * self.nu * fij /
              ((d_rho[d_idx] + s_rho[s_idx]) * (R2IJ + self.eta * HIJ * HIJ)))
        d_fx[d_idx] += fp * DWIJ[0] + fv * VIJ[0]
        d_fy[d_idx] += fp * DWIJ[1] + fv * VIJ[1]
        d_fz[d_idx] += fp * DWIJ[2] + fv * VIJ[2]


def sph_equations(t: Tank):
    """PySPH's WCSPH equations (as its WCSPHScheme builds them, with the Hughes-Graham wall
    correction and laminar viscosity) plus the coupling's two."""
    from pysph.sph.basic_equations import ContinuityEquation, XSPHCorrection
    from pysph.sph.equation import Group
    from pysph.sph.wc.basic import (ContinuityEquationDeltaSPH,
                                    ContinuityEquationDeltaSPHPreStep, MomentumEquation,
                                    TaitEOS, TaitEOSHGCorrection)
    from pysph.sph.wc.kernel_correction import GradientCorrection, GradientCorrectionPreStep
    from pysph.sph.wc.viscosity import LaminarViscosity

    both = ["fluid", "wall"]
    groups = [
        Group(equations=[
            TaitEOS(dest="fluid", sources=None, rho0=t.rho_f, c0=t.c0, gamma=7.0),
            TaitEOSHGCorrection(dest="wall", sources=None, rho0=t.rho_f, c0=t.c0, gamma=7.0),
        ], real=False),
    ]
    diffusion = []
    if t.delta_sph:
        # As PySPH's WCSPHScheme(delta_sph=True) builds it; it changes only the density rate,
        # so momentum is untouched.
        groups += [
            Group(equations=[GradientCorrectionPreStep(dest="fluid", sources=["fluid"], dim=3)],
                  real=False),
            Group(equations=[GradientCorrection(dest="fluid", sources=["fluid"]),
                             ContinuityEquationDeltaSPHPreStep(dest="fluid", sources=["fluid"])]),
        ]
        diffusion = [ContinuityEquationDeltaSPH(dest="fluid", sources=["fluid"], c0=t.c0,
                                                delta=0.1)]
    return groups + [
        Group(equations=[
            ContinuityEquation(dest="wall", sources=["fluid"]),
            ContinuityEquation(dest="fluid", sources=both),
            *diffusion,
            MomentumEquation(dest="fluid", sources=both, c0=t.c0, alpha=t.alpha, beta=0.0,
                             gz=-G),
            LaminarViscosity(dest="fluid", sources=both, nu=t.nu),
            CouplingAcceleration(dest="fluid", sources=None),
            XSPHCorrection(dest="fluid", sources=["fluid"]),
            WallReaction(dest="wall", sources=["fluid"], c0=t.c0, alpha=t.alpha, nu=t.nu),
        ]),
    ]


def tank_particles(t: Tank):
    """Fluid on a lattice with hydrostatic density; three wall layers below and around."""
    from pysph.base.utils import get_particle_array_wcsph

    dx, n_layers = t.dx, 3
    b = t.rho_f * t.c0 ** 2 / 7.0

    def hydrostatic_rho(z):
        return t.rho_f * (1.0 + t.rho_f * G * np.clip(t.depth - z, 0.0, None) / b) ** (1 / 7)

    n_side = round(t.width / dx)
    n_up = round(t.depth / dx)
    ax = (np.arange(n_side) + 0.5) * dx
    az = (np.arange(n_up) + 0.5) * dx
    x, y, z = (a.ravel() for a in np.meshgrid(ax, ax, az, indexing="ij"))

    wx = (np.arange(-n_layers, n_side + n_layers) + 0.5) * dx
    wz = (np.arange(-n_layers, n_up + 1) + 0.5) * dx
    gx, gy, gz = (a.ravel() for a in np.meshgrid(wx, wx, wz, indexing="ij"))
    outside = (gx < 0) | (gx > t.width) | (gy < 0) | (gy > t.width) | (gz < 0)
    gx, gy, gz = gx[outside], gy[outside], gz[outside]

    arrays = []
    for name, (px, py, pz) in (("fluid", (x, y, z)), ("wall", (gx, gy, gz))):
        rho = hydrostatic_rho(pz)
        pa = get_particle_array_wcsph(name=name, x=px, y=py, z=pz, rho=rho, m=rho * dx ** 3,
                                      h=np.full_like(px, t.h))
        for prop in ("cau", "cav", "caw", "fx", "fy", "fz"):
            pa.add_property(prop)
        pa.add_property("m_mat", stride=9)
        pa.add_property("gradrho", stride=3)
        pa.set_output_arrays(["x", "y", "z", "u", "v", "w", "rho", "p", "m", "h"])
        arrays.append(pa)
    return arrays


# --- tumble's side ----------------------------------------------------------------------------

def tumble_case(t: Tank, positions, velocities=None, floor=None):
    """A tumble case of glass spheres (no walls unless `floor`, a plane z = floor)."""
    def rows(a):
        return ", ".join(f"[{float(r[0])!r}, {float(r[1])!r}, {float(r[2])!r}]" for r in a)

    if velocities is None:
        velocities = np.zeros((len(positions), 3))
    case = f"""
[simulation]
dt = 1e-6
integrator = "symplectic_euler"   # every kick uses the coupling step's force: exact impulses
duration = 10.0
gravity = [0.0, 0.0, {-G!r}]
[model]
normal = "hertz"
normal_damping = "mindlin"
tangential = "mindlin"
[[material]]
name = "glass"
youngs_modulus = 5e8
poisson = 0.25
density = {t.rho_p!r}
[[material]]
name = "floor"
youngs_modulus = 5e8
poisson = 0.25
[[pair]]
materials = ["glass", "glass"]
friction = 0.3
restitution = 0.5
[[pair]]
materials = ["glass", "floor"]
friction = 0.3
restitution = 0.5
[[particles]]
material = "glass"
radius = {t.d_p / 2!r}
positions = [{rows(positions)}]
velocities = [{rows(velocities)}]
"""
    if floor is not None:
        case += f"""
[[wall]]
name = "floor"
kind = "plane"
material = "floor"
point = [0.0, 0.0, {floor!r}]
normal = [0.0, 0.0, 1.0]
"""
    return tumble.Simulation.from_toml(case)


class Coupler:
    """The post-step callback: exchanges forces and keeps the momentum ledger."""

    def __init__(self, t: Tank, sim, fluid, wall):
        self.t, self.sim, self.fluid, self.wall = t, sim, fluid, wall
        self.volume = math.pi * t.d_p ** 3 / 6
        self.area = math.pi * t.d_p ** 2 / 4
        self.pending = np.zeros(3)       # impulse the spheres got and the fluid gets next step
        self.gravity = np.zeros(3)
        self.walls = np.zeros(3)         # SPH walls on the fluid and tumble's on the spheres
        self.exchanged = 0.0             # sum of |impulse| exchanged, the scale of (c)
        self.booked = np.zeros(3)        # sum of |every impulse booked|, for the rounding bound
        self.last_dt = None
        self.contacts = 0
        self.p0 = self.momentum()
        self.abs_p0 = self.abs_momentum()
        self.rows = []

    def momentum(self):
        f = self.fluid
        pf = np.array([np.sum(f.m * f.u), np.sum(f.m * f.v), np.sum(f.m * f.w)])
        return pf + self.sim.masses @ self.sim.velocities

    def abs_momentum(self):
        """Sum of |m u| by component over fluid and spheres: the scale of the sums' rounding."""
        f = self.fluid
        pf = np.array([np.sum(np.abs(f.m * f.u)), np.sum(np.abs(f.m * f.v)),
                       np.sum(np.abs(f.m * f.w))])
        return pf + self.sim.masses @ np.abs(self.sim.velocities)

    def forces(self, points, velocities):
        """Drag and pressure-gradient force on each sphere, and what the fit found there."""
        f, t = self.fluid, self.t
        x = np.column_stack([f.x, f.y, f.z])
        volume = f.m / f.rho
        values = np.column_stack([f.u, f.v, f.w, f.p, f.rho])
        out, spread = [], []
        for point, v in zip(points, velocities):
            a, grad, near, w = fit_at(point, x, volume, values, t.h)
            u_f, rho_f, grad_p = a[:3], a[4], grad[3]
            slip = u_f - v
            speed = np.linalg.norm(slip)
            drag = np.zeros(3)
            if speed > 0:
                re = rho_f * speed * t.d_p / t.mu
                drag = 0.5 * rho_f * schiller_naumann_cd(re) * self.area * speed * slip
            pressure = -self.volume * grad_p
            out.append(dict(drag=drag, pressure=pressure, slip=slip, u_f=u_f, rho_f=rho_f))
            if t.spread_hdx != t.hdx:
                w = volume * cubic_spline(np.linalg.norm(x - point, axis=1), t.spread_hdx * t.dx)
                near = w > 0
                w = w[near]
            spread.append((near, w / w.sum()))
        return out, spread

    def __call__(self, solver):
        """Before each SPH step: book the last step, exchange this step's forces.

        Both sides get the same impulse F dt over the same step (dt as the solver is about to
        take it, so an adaptive or shortened step stays exact): tumble at once, the fluid
        during the step, through CouplingAcceleration."""
        f, sim, dt = self.fluid, self.sim, solver.dt
        g = np.array([0.0, 0.0, -G])
        sph_wall, fluid_gravity = np.zeros(3), np.zeros(3)
        if self.last_dt is not None:
            # The wall forces of the last step's (PEC's single) evaluation, and its gravity.
            sph_wall = -self.last_dt * np.array([np.sum(self.wall.fx), np.sum(self.wall.fy),
                                                 np.sum(self.wall.fz)])
            fluid_gravity = self.last_dt * g * np.sum(f.m)
        found, spread = self.forces(sim.positions, sim.velocities)
        force = np.array([s["drag"] + s["pressure"] for s in found])
        report = sim.step_with_external_forces(force, dt)
        tumble_wall = np.asarray(report["wall_impulse"])
        sphere_gravity = dt * g * np.sum(sim.masses)
        self.pending = force.sum(axis=0) * dt
        self.walls += sph_wall + tumble_wall
        self.gravity += fluid_gravity + sphere_gravity
        for x in (sph_wall, tumble_wall, fluid_gravity, sphere_gravity, self.pending):
            self.booked += np.abs(x)
        self.exchanged += np.abs(force).sum() * dt
        self.last_dt = dt

        f.cau[:] = 0.0
        f.cav[:] = 0.0
        f.caw[:] = 0.0
        for fs, (near, share) in zip(force if self.t.two_way else [], spread):
            m = f.m[near]
            f.cau[near] -= fs[0] * share / m
            f.cav[near] -= fs[1] * share / m
            f.caw[near] -= fs[2] * share / m

        # The fluid at the start of the step, the spheres at its end, with the step's
        # exchange still to reach the fluid.
        residual = self.momentum() - self.p0 - self.gravity - self.walls - self.pending
        # Rounding: each step adds a few terms (recursive summation errs by at most n eps sum
        # |x|, Higham 2002, 4.2), the largest gravity and the walls (along z); the pair forces
        # that cancel inside the fluid are of their size. The momenta are pairwise sums.
        n = 8 * (len(self.rows) + 1)
        scale = n * self.booked.sum() + math.log2(len(f.m)) * (
            self.abs_momentum().sum() + self.abs_p0.sum())
        self.contacts = max(self.contacts, report["contacts"])
        self.rows.append(dict(t=solver.t, found=found, z=sim.positions[:, 2].copy(),
                              v=sim.velocities.copy(), residual=residual,
                              exchanged=self.exchanged,
                              bound=np.finfo(float).eps * scale))


def run(t: Tank, sim, duration, out: pathlib.Path, name):
    """Runs PySPH with the coupler for `duration` seconds; returns the coupler."""
    from pysph.base.kernels import CubicSpline
    from pysph.solver.application import Application
    from pysph.solver.solver import Solver
    from pysph.sph.integrator import PECIntegrator
    from pysph.sph.integrator_step import WCSPHStep

    class CoupledTank(Application):
        def create_particles(self):
            fluid, wall = tank_particles(t)
            self.coupler = Coupler(t, sim, fluid, wall)
            return [fluid, wall]

        def create_equations(self):
            return sph_equations(t)

        def create_solver(self):
            integrator = PECIntegrator(fluid=WCSPHStep(), wall=WCSPHStep())
            return Solver(kernel=CubicSpline(dim=3), dim=3, integrator=integrator, dt=t.dt,
                          tf=duration, adaptive_timestep=False, pfreq=10 ** 9)

        def pre_step(self, solver):
            self.coupler(solver)

    app = CoupledTank(fname=name, output_dir=str(out / name))
    app.run(["--disable-output", "-q", "--max-steps", str(round(duration / t.dt))] + OPTIONS)
    return app.coupler


def hydrostatic(t: Tank, duration, out):
    """(a) A sphere resting on a tumble plane at mid-depth: buoyancy over rho_f V g."""
    z = 0.5 * t.depth
    sim = tumble_case(t, [[t.width / 2, t.width / 2, z]], floor=z - t.d_p / 2)
    c = run(t, sim, duration, out, "hydrostatic")
    weight = t.rho_f * math.pi * t.d_p ** 3 / 6 * G
    return c, np.array([[r["t"], r["found"][0]["pressure"][2] / weight] for r in c.rows])


def settling(t: Tank, duration, out):
    """(b) One sphere released at rest at 0.8 of the depth, settling."""
    sim = tumble_case(t, [[t.width / 2, t.width / 2, 0.8 * t.depth]])
    c = run(t, sim, duration, out, "settling")
    return c, np.array([[r["t"], r["v"][0, 2], r["found"][0]["slip"][2], r["z"][0]]
                        for r in c.rows])


def thrown(t: Tank, duration, out, seed=7):
    """(c) Spheres thrown about in the tank, meeting each other and a floor at 0.58 depth."""
    rng = np.random.default_rng(seed)
    # On a 3 x 2 grid of 3 mm about the centre, 0.62 of the depth up; thrown at random.
    c = np.array([0.5 * t.width, 0.5 * t.width, 0.62 * t.depth])
    x = c + np.array([[i * 0.003, j * 0.003, 0.0] for i in (-1, 0, 1) for j in (-0.5, 0.5)])
    v = rng.uniform(-0.15, 0.15, (len(x), 3)) - [0.0, 0.0, 0.2]
    sim = tumble_case(t, x, v, floor=0.58 * t.depth)
    return run(t, sim, duration, out, "thrown")


def ode_settling(t: Tank, duration, dt=1e-5):
    """The sphere's velocity in a fluid at rest, m dw/dt = -(m - rho_f V) g + F_d(-w), by RK4
    (the closed form's dynamics, with no fluid motion and no added mass, as the coupling)."""
    volume = math.pi * t.d_p ** 3 / 6
    m = t.rho_p * volume
    area = math.pi * t.d_p ** 2 / 4

    def accel(w):
        s = abs(w)
        drag = 0.0
        if s > 0:
            re = t.rho_f * s * t.d_p / t.mu
            drag = -0.5 * t.rho_f * schiller_naumann_cd(re) * area * s * w
        return (-(m - t.rho_f * volume) * G + drag) / m

    ts, ws, w = [0.0], [0.0], 0.0
    for k in range(round(duration / dt)):
        k1 = accel(w)
        k2 = accel(w + 0.5 * dt * k1)
        k3 = accel(w + 0.5 * dt * k2)
        k4 = accel(w + dt * k3)
        w += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ts.append((k + 1) * dt)
        ws.append(w)
    return np.array(ts), np.array(ws)


# --- the checks -------------------------------------------------------------------------------

def lattice_gradient_factor(hdx):
    """K = -sum_j V_j dW/dx (x_ij) x_ij over a cubic lattice (V = dx^3): the factor by which
    the SPH pressure gradient of a linear field on the lattice falls short of the field's
    gradient (K = 1 for an exact quadrature). In equilibrium the fluid's particle pressures
    balance gravity through that operator, so their true gradient is rho g / K."""
    n = math.ceil(2 * hdx)             # the support, 2h
    g = np.arange(-n, n + 1)
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    r = np.sqrt(x ** 2 + y ** 2 + z ** 2)
    q = r / hdx
    dw = np.where(q < 1, -3 * q + 2.25 * q ** 2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
    dw /= math.pi * hdx ** 4
    with np.errstate(invalid="ignore", divide="ignore"):
        return float(-np.sum(np.where(r > 0, dw * x * x / r, 0.0)))


def hydrostatic_density(t: Tank, z):
    """rho(z) from Tait's equation under the hydrostatic pressure rho_0 g (H - z)."""
    b = t.rho_f * t.c0 ** 2 / 7.0
    return t.rho_f * (1.0 + t.rho_f * G * (t.depth - z) / b) ** (1 / 7)


def mean_and_error(values, batches=5):
    """Time mean and its standard error from batch means (the samples are correlated over an
    acoustic period, so the naive SD / sqrt(n) would be too small)."""
    means = [b.mean() for b in np.array_split(values, batches)]
    return float(np.mean(values)), float(np.std(means, ddof=1) / math.sqrt(batches))


def self_gradient(t: Tank):
    """s = V W_s(0) / 3: the sphere's own reaction, spread with the kernel W_s, raises the
    pressure gradient at it by s F / V for a force F (the irrotational part of a radial force
    density at its centre is a third of it; the fit averages it over its support, so this is
    an upper bound)."""
    h_s = t.spread_hdx * t.dx
    return math.pi * t.d_p ** 3 / 6 / (math.pi * h_s ** 3) / 3


def check_buoyancy(t: Tank, b, skip=0.01):
    """(a) Buoyancy over rho_f V g at rest, after `skip` s of start-up acoustics.

    1 for a continuum. The SPH fluid's own pressure gradient is rho(z) g / K, b0 of it: K the
    lattice gradient factor (0.9935 at h/dx 1.3), rho(z)/rho_0 the compressibility (Tait). The
    reaction of the buoyancy adds at most s of the force (self_gradient), so the expected
    interval is [b0, b0 / (1 - s)]. Pass: the time mean within three standard errors of it."""
    k = lattice_gradient_factor(t.hdx)
    b0 = hydrostatic_density(t, 0.5 * t.depth) / t.rho_f / k
    hi = b0 / (1 - self_gradient(t)) if t.two_way else b0
    x = b[b[:, 0] > skip, 1]
    mean, se = mean_and_error(x)
    return dict(mean=mean, sd=float(x.std()), se=se, k=k, expected=[b0, hi],
                passed=bool(b0 - 3 * se <= mean <= hi + 3 * se))


def check_settling(t: Tank, s, c, window=0.02):
    """(b) The terminal slip speed against the Schiller-Naumann balance.

    Over the last `window` s; the run lasts over eight relaxation times of the sphere, so it
    is within 3e-4 of terminal speed. The closed form with buoyancy rho_f V g gives w_SN. The
    fluid's buoyancy is b0 rho_f V g (check (a)), and the reaction of the whole force on the
    sphere (its weight rho_p V g at terminal speed) adds at most s rho_p V g: the expected
    slip lies between the balances with these two buoyancies. Pass: within three standard
    errors of that interval. Also reported: the error against w_SN, and against the balance
    with the buoyancy measured at the sphere in the window."""
    late = s[:, 0] > s[-1, 0] - window
    slip, slip_se = mean_and_error(s[late, 2])
    volume = math.pi * t.d_p ** 3 / 6
    weight = t.rho_f * volume * G
    b0 = hydrostatic_density(t, s[late, 3].mean()) / t.rho_f / lattice_gradient_factor(t.hdx)
    extra = self_gradient(t) * t.rho_p * volume * G if t.two_way else 0.0
    w_fast, w_slow = (terminal_velocity(t, buoyancy=b0 * weight),
                      terminal_velocity(t, buoyancy=b0 * weight + extra))
    found = [r["found"][0] for r, keep in zip(c.rows, late) if keep]
    buoy = float(np.mean([f["pressure"][2] for f in found])) / weight
    w_sn = terminal_velocity(t)
    w_measured = terminal_velocity(t, buoyancy=buoy * weight)
    return dict(slip=slip, slip_se=slip_se, sphere=float(s[late, 1].mean()),
                closed_form=w_sn, expected=[w_slow, w_fast], buoyancy=buoy,
                measured_balance=w_measured, error_closed=slip / w_sn - 1,
                error_measured=slip / w_measured - 1,
                passed=bool(w_slow - 3 * slip_se <= slip <= w_fast + 3 * slip_se))


def check_momentum(c):
    """(c) Fluid plus particle momentum against its start plus gravity and wall impulses (SPH
    walls on the fluid, tumble's walls on the spheres) plus the last exchange, which the
    spheres have and the fluid gets next step. Pass: every component of the residual, at
    every step, within the rounding bound of the sums that made it."""
    res = np.array([np.abs(r["residual"]).max() for r in c.rows])
    bound = np.array([r["bound"] for r in c.rows])
    return dict(max_residual=float(res.max()), max_bound=float(bound.max()),
                exchanged=c.exchanged, most_contacts=c.contacts,
                worst_over_exchanged=float(res.max() / c.exchanged),
                passed=bool(np.all(res <= bound)))


def run_checks(out: pathlib.Path, durations=(0.12, 0.12, 0.06), t=None):
    """Runs the three cases, writes their series and summary.json under `out`; returns the
    summary (one dict per check, each with `passed`)."""
    t = t or Tank()
    out.mkdir(parents=True, exist_ok=True)
    c_a, b = hydrostatic(t, durations[0], out)
    c_b, s = settling(t, durations[1], out)
    c_c = thrown(t, durations[2], out)
    summary = dict(
        tank=dataclasses.asdict(t),
        buoyancy=check_buoyancy(t, b),
        settling=check_settling(t, s, c_b),
        momentum={name: check_momentum(c) for name, c in
                  (("hydrostatic", c_a), ("settling", c_b), ("thrown", c_c))},
    )
    write_csv(out / "hydrostatic.csv", ["t", "buoyancy_over_rho_V_g"], b)
    write_csv(out / "settling.csv", ["t", "w_sphere", "slip_speed", "z"], s)
    for name, c in (("hydrostatic", c_a), ("settling", c_b), ("thrown", c_c)):
        rows = [[r["t"], *r["residual"], r["bound"], r["exchanged"]] for r in c.rows]
        write_csv(out / f"momentum-{name}.csv",
                  ["t", "res_x", "res_y", "res_z", "bound", "exchanged"], rows)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    return summary


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows([[repr(float(x)) for x in row] for row in rows])


def figures(out: pathlib.Path, summary):
    """The settling speed against time and the buoyancy error (PNG, matplotlib)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = Tank(**summary["tank"])
    s = np.loadtxt(out / "settling.csv", delimiter=",", skiprows=1)
    ts, ws = ode_settling(t, s[-1, 0])
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=150)
    ax.plot(s[:, 0] * 1e3, -s[:, 1] * 1e3, label="sphere speed (tumble)")
    ax.plot(s[:, 0] * 1e3, s[:, 2] * 1e3, label="slip speed |u_f - v_p| (drag acts on it)")
    ax.plot(ts * 1e3, -ws * 1e3, "k--", lw=1, label="same drag law, fluid at rest (RK4)")
    ax.axhline(summary["settling"]["closed_form"] * 1e3, color="grey", lw=0.8, ls=":",
               label="Schiller-Naumann terminal speed")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("downward speed (mm/s)")
    re = t.rho_f * summary["settling"]["closed_form"] * t.d_p / t.mu
    ax.set_title(f"1 mm glass sphere settling in PySPH fluid (mu {t.mu} Pa s, Re {re:.2f})",
                 fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "settling-velocity.png")

    b = np.loadtxt(out / "hydrostatic.csv", delimiter=",", skiprows=1)
    a = summary["buoyancy"]
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=150)
    ax.plot(b[:, 0] * 1e3, (b[:, 1] - 1) * 100, lw=0.8, label="-V grad p at the sphere")
    ax.axhspan((a["expected"][0] - 1) * 100, (a["expected"][1] - 1) * 100, color="C1",
               alpha=0.3, label=f"expected: the SPH fluid's rho(z) g / K (K = {a['k']:.4f}) "
                                "to its own reaction's bound")
    ax.axhline((a["mean"] - 1) * 100, color="k", lw=0.8,
               label=f"time mean after 10 ms: {100 * (a['mean'] - 1):+.2f} "
                     f"+- {100 * a['se']:.2f} %")
    ax.axhline(0, color="grey", lw=0.6)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("buoyancy / (rho_f V g) - 1 (%)")
    ax.set_title("Sphere at rest at mid-depth of a hydrostatic PySPH tank", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "buoyancy-error.png")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=pathlib.Path, required=True, help="folder for the results")
    ap.add_argument("--duration", type=float, nargs=3, default=(0.12, 0.12, 0.06),
                    metavar=("A", "B", "C"), help="seconds of each check's run")
    ap.add_argument("--figures", action="store_true", help="draw the PNGs (needs matplotlib)")
    args = ap.parse_args(argv)
    summary = run_checks(args.out, args.duration)
    a, b = summary["buoyancy"], summary["settling"]
    print(f"(a) buoyancy / rho_f V g = {a['mean']:.4f} +- {a['se']:.4f} (SD {a['sd']:.4f}); "
          f"expected {a['expected'][0]:.4f} to {a['expected'][1]:.4f}: "
          f"{'pass' if a['passed'] else 'FAIL'}")
    print(f"(b) slip {b['slip']:.5f} +- {b['slip_se']:.5f} m/s, expected "
          f"{b['expected'][0]:.5f} to {b['expected'][1]:.5f}: "
          f"{'pass' if b['passed'] else 'FAIL'}; Schiller-Naumann {b['closed_form']:.5f} "
          f"({100 * b['error_closed']:+.2f} %), balance with the measured buoyancy "
          f"{b['measured_balance']:.5f} ({100 * b['error_measured']:+.3f} %); sphere "
          f"{-b['sphere']:.5f} m/s")
    for name, m in summary["momentum"].items():
        print(f"(c) {name}: worst residual {m['max_residual']:.2e} kg m/s, rounding bound "
              f"{m['max_bound']:.2e}, exchanged {m['exchanged']:.2e}: "
              f"{'pass' if m['passed'] else 'FAIL'}")
    if args.figures:
        figures(args.out, summary)
    ok = a["passed"] and b["passed"] and all(m["passed"] for m in summary["momentum"].values())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
