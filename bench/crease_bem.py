"""Elastic half-space check of the mesh crease rule (issue 24, item 5; docs/physics.md).

A frictionless elastic sphere (paraboloid, R = 1, E* = 1) pressed into a rigid V-groove whose
faces rise with slope t either side of the crease: the boundary-element solution of the
contact (Polonsky and Keer 1999, conjugate gradients with the non-negative pressure
constraint; Love's 1929 influence of uniform pressure on a rectangle, convolved by FFT) against
two independent Hertz contacts and against tumble's crease rule. Written apart from tumble;
needs numpy only (pip install numpy). Usage: python3 bench/crease_bem.py [grid, default 96].

zeta = t sqrt(R / dn) is the distance of each face's contact point from the crease over its
Hertz radius a = sqrt(R dn), dn each face's overlap. Where zeta >= 1 the rule gives two
independent Hertz contacts; below, each bears the part of its disc on its own side of the
crease, (acos(-zeta) + zeta sqrt(1 - zeta^2)) / pi.
"""
import sys
import numpy as np


def love(x, y, dx, dy):
    """Surface deflection at (x, y) from unit pressure on [-dx/2, dx/2] x [-dy/2, dy/2]."""
    def f(a, b):
        r = np.sqrt(a * a + b * b)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = np.where(np.abs(a) > 0, a * np.log((b + r) / np.where(r - b > 0, r - b, 1e-300)), 0.0)
            t2 = np.where(np.abs(b) > 0, b * np.log((a + r) / np.where(r - a > 0, r - a, 1e-300)), 0.0)
        return 0.5 * (t1 + t2)
    a1, a2, b1, b2 = x + dx / 2, x - dx / 2, y + dy / 2, y - dy / 2
    return (f(a1, b1) - f(a1, b2) - f(a2, b1) + f(a2, b2)) / np.pi


def groove_force(t, dn, n):
    """Total force when each face's overlap is dn (rigid approach dn - t^2/2 past the crease)."""
    a = np.sqrt(dn)
    half = 1.25 * (t + a)
    x = np.linspace(-half, half, n)
    dx = x[1] - x[0]
    X, Y = np.meshgrid(x, x, indexing="ij")
    h = (X ** 2 + Y ** 2) / 2 - t * np.abs(X) - (dn - t * t / 2)
    k = np.arange(-n + 1, n) * dx
    KX, KY = np.meshgrid(k, k, indexing="ij")
    K = love(KX, KY, dx, dx)
    shape = (2 * n, 2 * n)
    Kf = np.fft.rfft2(np.roll(np.pad(K, ((0, 1), (0, 1))), (-(n - 1), -(n - 1)), axis=(0, 1)), s=shape)

    def deflection(p):
        return np.fft.irfft2(np.fft.rfft2(p, s=shape) * Kf, s=shape)[:n, :n]

    p = np.where(h < 0, -h, 0.0) * 0.1
    d = np.zeros_like(p)
    G = 1.0
    for it in range(2000):
        g = h + deflection(p)
        S = p > 0
        Gn = np.sum(g[S] ** 2)
        d = np.where(S, g + (Gn / G) * d, 0.0) if it > 0 else np.where(S, g, 0.0)
        G = Gn
        r = deflection(d)
        tau = np.sum(g[S] * d[S]) / max(np.sum(r[S] * d[S]), 1e-300)
        p = np.maximum(p - tau * d, 0.0)
        g2 = h + deflection(p)
        J = (p == 0) & (g2 < 0)
        if J.any():
            p[J] -= tau * g2[J]
            d[:] = 0
            G = 1.0
        elif np.sqrt(G) < 1e-9 * dn:
            break
    return p.sum() * dx * dx


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 96
    hertz = lambda dn: 4 / 3 * dn ** 1.5
    print("zeta,bem_over_two_hertz,rule_over_two_hertz")
    t = 0.02
    for zeta in [0.2, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0, 3.0]:
        dn = (t / zeta) ** 2
        bem = groove_force(t, dn, n) / (2 * hertz(dn))
        z = min(zeta, 1.0)
        rule = (np.arccos(-z) + z * np.sqrt(1 - z * z)) / np.pi
        print(f"{zeta:.1f},{bem:.4f},{rule:.4f}")


if __name__ == "__main__":
    main()
