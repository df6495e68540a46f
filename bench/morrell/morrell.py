#!/usr/bin/env python3
"""Morrell's C-model (continuum) net power of a tumbling mill's cylindrical section, dry
charge, no slurry pool: a second implementation, written apart from tumble's
(src/run/analysis/morrell.rs), whose values src/run/analysis/morrell.rs's tests check.

Equations and coefficients: Morrell (1996), "Power draw of wet tumbling mills and its
relationship to charge dynamics, Part 2", Trans. IMM C105, C54-C62, as listed in
docs/validation.md ("Lifter mill power against Morrell's C-model"), which also says where
they were read. SI units: P in W.

    python3 bench/morrell/morrell.py
"""

import math

G = 9.81


def net_power(radius, length, fill, fraction, density):
    """Net power (W) of the charge: mill radius inside the liners (m), length (m), fill J
    (charge volume over mill volume), fraction of critical speed phi, charge bulk density."""
    j, phi = fill, fraction
    n_m = phi * 42.3 / math.sqrt(2.0 * radius) / 60.0          # rev/s
    phi_c = max(phi, 0.35 * (3.364 - j))
    toe = 2.5307 * (1.2796 - j) * (1.0 - math.exp(-19.42 * (phi_c - phi))) + math.pi / 2
    shoulder = math.pi / 2 - (toe - math.pi / 2) * ((0.3386 + 0.1041 * phi) + (1.54 - 2.5673 * phi) * j)
    span = 2.0 * math.pi + shoulder - toe
    r_mean = radius / 2.0 * (1.0 + math.sqrt(1.0 - 2.0 * math.pi * j / span))
    t_c = (2.0 * math.pi - toe + shoulder) / (2.0 * math.pi * n_m / 2.0)
    t_f = math.sqrt(2.0 * r_mean * (math.sin(shoulder) - math.sin(toe)) / G)
    beta = t_c / (t_f + t_c)
    r_i = radius * math.sqrt(1.0 - 2.0 * math.pi * beta * j / span)
    z = (1.0 - j) ** 0.4532
    lift = (math.pi * G * length * n_m * radius / (3.0 * (radius - z * r_i))
            * (2.0 * radius ** 3 - 3.0 * z * radius ** 2 * r_i + r_i ** 3 * (3.0 * z - 2.0))
            * density * (math.sin(shoulder) - math.sin(toe)))
    kinetic = (length * density * (n_m * radius * math.pi / (radius - z * r_i)) ** 3
               * ((radius - z * r_i) ** 4 - r_i ** 4 * (z - 1.0) ** 4))
    return {"toe": toe, "shoulder": shoulder, "r_i": r_i, "lift": lift, "kinetic": kinetic,
            "net": lift + kinetic}


if __name__ == "__main__":
    # The values src/run/analysis/morrell.rs's tests use: the lifter drum (R = 0.1205 m, L = 0.064 m),
    # glass beads at packing 0.6 (1473.6 kg/m^3), and an industrial ball mill (R = 2.5 m,
    # L = 6 m, 4650 kg/m^3).
    for args in [(0.1205, 0.064, 0.192, 0.5, 1473.6), (0.1205, 0.064, 0.384, 0.75, 1473.6),
                 (0.1205, 0.064, 0.384, 0.9, 1473.6), (2.5, 6.0, 0.35, 0.75, 4650.0)]:
        r = net_power(*args)
        print(args, " ".join(f"{k}={v!r}" for k, v in r.items()))
