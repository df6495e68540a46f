#!/usr/bin/env python3
"""Weak- and strong-scaling model of a decomposed tumble run (issue 26, docs/performance.md,
"Runs across ranks: the scaling model"). Standard library only.

    python3 bench/scaling-model.py [--cp NS] [--ghost-depth M] [--imbalance F] ...

From quantities measured on one machine (the per-particle-step cost, the ghost layer's depth,
the bytes a rank sends per step, the load imbalance: the defaults are the 2026-12-24
measurements, each flag says where it comes from), and a stated network model, it predicts
the time per step of one rank and the parallel efficiency

    E = c_p n / ( c_p (1 + omega) (n + kappa g) (1 + iota) + c_x (n + g) / k + T_comm )

(c_p the undivided run's cost, omega a rank's extra cost per particle, c_x the exchange's
packing per particle per rebuild, k the steps between rebuilds), so E is against the undivided
run on one thread, and the line P = 1 shows what the split path itself costs.

for n particles per rank, g ghosts per rank, on P ranks, for two decompositions (slabs, as
built; cubic bricks, recursive bisection, not built) and two ways of exchanging (the built
MPI_Alltoallv over all ranks; a neighbour-only exchange, not built). Then it ranks the
hybrid layouts (ranks x threads) of a 64-core node.
"""

import argparse
import math

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
# --- measured (docs/performance.md gives the commands) -------------------------------------
p.add_argument("--cp", type=float, default=None,
               help="ns per particle-step on one thread, the 10^5-bead lifter drum "
                    "(tumble bench --scaling 100000 --threads 1); required")
p.add_argument("--ghost-depth", type=float, default=None,
               help="m: the ghost layer's effective depth, ghosts per slab face over the bed's "
                    "number density and cross-section (tumble check-ranks --scaling 100000 on "
                    "2 ranks); required")
p.add_argument("--density", type=float, default=None,
               help="beads per m^3 of bed (the same run: 10^5 beads over the bed's volume); required")
p.add_argument("--imbalance", type=float, default=0.03,
               help="time lost waiting for the slowest rank, a fraction of the compute "
                    "(check-ranks' exchange time on 2 ranks less its transfer time)")
p.add_argument("--rank-overhead", type=float, default=0.3,
               help="extra cost per particle-step of a rank's step over the undivided one, "
                    "exchanges left out (one rank of tumble check-ranks against tumble bench: "
                    "the Morton order's locality, the exact wall-load sums, the triangle caches "
                    "rebuilt after each exchange)")
p.add_argument("--kappa", type=float, default=0.5,
               help="extra pair work per ghost, in particle-steps: a ghost's pairs with owned "
                    "beads are evaluated on both ranks (about half of its pairs)")
p.add_argument("--thread-efficiency", type=float, default=0.886,
               help="2-thread efficiency at 10^5 beads (docs/performance.md, Scaling)")
p.add_argument("--walls", type=int, default=3, help="walls whose loads are reduced exactly each step")
p.add_argument("--rebuild-every", type=float, default=83.0,
               help="steps between neighbour-list rebuilds (each one an exchange), from the same "
                    "run (500 steps, 6 rebuilds)")
p.add_argument("--migrate-bytes-per-ghost", type=float, default=900.0,
               help="bytes a rank sends at a rebuild per ghost it holds, from the same run: its "
                    "bytes per step less the halo's and the reductions', times the steps "
                    "between rebuilds, over its ghosts")
p.add_argument("--exchange-cost", type=float, default=None,
               help="s of packing and unpacking per particle a rank holds, per rebuild (the "
                    "exchange's work beyond the neighbour-list build an undivided rebuild does "
                    "too); required")
# --- network model (stated, not measured here) ---------------------------------------------
p.add_argument("--latency", type=float, default=1.5e-6, help="s per message between nodes (InfiniBand HDR MPI)")
p.add_argument("--bandwidth", type=float, default=12e9, help="bytes/s of a node's link, shared by its ranks")
p.add_argument("--ranks-per-node", type=int, default=64)
p.add_argument("--shm-bandwidth", type=float, default=5e9,
               help="bytes/s a rank moves through shared memory to a rank of its own node")
p.add_argument("--pair-overhead", type=float, default=0.3e-6,
               help="s per rank pair in an MPI_Alltoallv over all ranks, empty messages included "
                    "(pairwise exchange: P-1 steps)")
a = p.parse_args()
for name in ("cp", "ghost_depth", "density", "exchange_cost"):
    if getattr(a, name) is None:
        p.error(f"--{name.replace('_', '-')} is required (a measured value; see docs/performance.md)")

cp = a.cp * 1e-9
h, rho = a.ghost_depth, a.density
DIGITS = 68  # src/base/exact.rs


def allreduce(nbytes, P):
    """Recursive doubling: log2 P rounds of one message each way."""
    if P == 1:
        return 0.0
    rounds = math.ceil(math.log2(P))
    return rounds * (a.latency + nbytes / a.bandwidth * a.ranks_per_node)


def ghosts(n, P, shape, cross_section=None):
    """Ghosts of a rank owning n beads: a brick's shell, or a slab's two faces."""
    if shape == "bricks":
        side = (n / rho) ** (1 / 3)
        return rho * ((side + 2 * h) ** 3 - side ** 3), 26
    return 2 * rho * cross_section * h, 2


def step_time(n, P, shape, exchange, cross_section=None, threads=1, eff_t=1.0):
    g, neighbours = ghosts(n, P, shape, cross_section) if P > 1 else (0.0, 0)
    compute = cp * (1 + a.rank_overhead) * (n + a.kappa * g) / (threads * eff_t)
    compute *= 1 + (a.imbalance if P > 1 else 0.0)
    # Packing and unpacking at each rebuild (on one thread: it is not threaded).
    compute += a.exchange_cost * (n + g) / a.rebuild_every
    share = a.bandwidth / a.ranks_per_node  # a rank's share of its node's link
    # A node's bricks form a cube of c^3: 1/c of their faces face another node; the rest of
    # the traffic stays in the node's shared memory.
    off = 1 / a.ranks_per_node ** (1 / 3) if shape == "bricks" else 1.0
    per_byte = off / share + (1 - off) / a.shm_bandwidth
    halo_bytes = 72 * g
    migrate = a.migrate_bytes_per_ghost * g
    if exchange == "all-to-all" and P > 1:
        # Two MPI calls per exchange (counts, then data), each visiting every other rank.
        a2a = 2 * (P - 1) * a.pair_overhead
    else:
        a2a = 2 * neighbours * a.latency if P > 1 else 0.0
    comm = 0.0
    if P > 1:
        comm += a2a + halo_bytes * per_byte
        comm += (a2a + migrate * per_byte) / a.rebuild_every
        comm += allreduce(8, P)  # the rebuild vote
        comm += allreduce(8 * (DIGITS + 3) * 6 * a.walls, P)  # the exact wall loads
    return compute, comm, g


def efficiency(n, P, shape, exchange, cross_section=None, threads=1, eff_t=1.0):
    compute, comm, g = step_time(n, P, shape, exchange, cross_section, threads, eff_t)
    return cp * n / (threads * (compute + comm)), compute + comm, g


print("Inputs: c_p = %.1f ns/particle-step (a rank: +%.0f%%), ghost depth %.2f mm, %.3g beads/m^3, imbalance %.1f%%, kappa %.2f,"
      % (a.cp, 100 * a.rank_overhead, 1e3 * h, rho, 100 * a.imbalance, a.kappa))
print("        exchange %.2g s per particle per rebuild, a rebuild every %.0f steps, %.0f bytes per ghost per rebuild"
      % (a.exchange_cost, a.rebuild_every, a.migrate_bytes_per_ghost))
print("Network: latency %.2g s, %.3g bytes/s per node shared by %d ranks; all-to-all %.2g s per rank pair"
      % (a.latency, a.bandwidth, a.ranks_per_node, a.pair_overhead))
print()

# A mill of 10^8 beads: the scaling drum's shape (L = D/2, bed 30% of the volume) grown.
N = 1e8
bed = N / rho
D = (bed / 0.3 / (math.pi / 8)) ** (1 / 3)
L = D / 2
# Slabs along the bed's longest extent (across the drum): the bed's cross-section there is
# about its depth times the drum's length.
depth = 0.4 * D
print("The 10^8-bead mill: D = %.2f m, L = %.2f m, bed %.2f m^3" % (D, L, bed))
print()

print("Weak scaling, 10^5 beads per rank (bricks; slabs of the mill would be thinner than "
      "the ghost layer from P = %d on):" % int(D / (2 * h)))
print("%6s %12s %10s %12s %14s %14s" % ("P", "beads", "ghosts/n", "us/step", "E all-to-all", "E neighbours"))
n = 1e5
for P in (1, 64, 128, 256, 512, 1024):
    e1, t1, g = efficiency(n, P, "bricks", "all-to-all")
    e2, t2, _ = efficiency(n, P, "bricks", "neighbours")
    print("%6d %12.3g %10.3f %12.0f %14.3f %14.3f" % (P, n * P, g / n if P > 1 else 0, 1e6 * t1, e1, e2))
print()

print("Strong scaling, 10^8 beads:")
print("%6s %12s %10s %14s %14s %16s" % ("P", "beads/rank", "ghosts/n", "E bricks a2a", "E bricks nbr", "slabs ghosts/n"))
for P in (64, 128, 256, 512, 1024):
    n = N / P
    e1, _, g = efficiency(n, P, "bricks", "all-to-all")
    e2, _, _ = efficiency(n, P, "bricks", "neighbours")
    gs, _ = ghosts(n, P, "slabs", depth * L)
    thin = " (thinner than h)" if D / P < 2 * h else ""
    print("%6d %12.3g %10.3f %14.3f %14.3f %16.2f%s" % (P, n, g / n, e1, e2, gs / n, thin))
print()

# Hybrid layouts of a 64-core node: threads' efficiency from Amdahl's law fitted to the
# measured 2-thread efficiency (one point: an extrapolation).
s = 2 / (2 * a.thread_efficiency) - 1
print("Hybrid layout of 16 nodes x 64 cores for 10^8 beads (thread efficiency: Amdahl's law with "
      "serial fraction %.3f, fitted to %.1f%% at 2 threads):" % (s, 100 * a.thread_efficiency))
print("%8s %8s %12s %12s %14s %14s" % ("ranks", "threads", "beads/rank", "ghosts/n", "E a2a", "E neighbours"))
best = {}
for threads in (1, 2, 4, 8, 16, 32, 64):
    ranks_node = 64 // threads
    P = 16 * ranks_node
    n = N / P
    speedup = 1 / (s + (1 - s) / threads)
    eff_t = speedup / threads
    keep = a.ranks_per_node
    a.ranks_per_node = ranks_node
    e1, _, g = efficiency(n, P, "bricks", "all-to-all", threads=threads, eff_t=eff_t)
    e2, _, _ = efficiency(n, P, "bricks", "neighbours", threads=threads, eff_t=eff_t)
    a.ranks_per_node = keep
    best[(ranks_node, threads)] = (e1, e2)
    print("%8d %8d %12.3g %12.3f %14.3f %14.3f" % (ranks_node, threads, n, g / n, e1, e2))
b1 = max(best, key=lambda k: best[k][0])
b2 = max(best, key=lambda k: best[k][1])
print()
print("Recommended per node: %d ranks x %d threads with the built exchange, %d x %d with a "
      "neighbour exchange" % (b1[0], b1[1], b2[0], b2[1]))
