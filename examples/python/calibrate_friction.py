"""Calibrating bead-bead friction against the angle of repose, as EDEM sells it (issue 25,
item 4): the fast validation drum run once per friction value, in parallel processes, each
run's dynamic angle of repose read by tumble.analyze, and the angle plotted against friction.

    pip install ./python matplotlib
    python3 examples/python/calibrate_friction.py --out runs/calibration \
        --frictions 0.05 0.15 0.3 0.5 --duration 6 --processes 2

Each run is cases/xu2010-fast/xu2010-fast-20rpm.toml with its glass-glass friction replaced
and its duration shortened (the drum starts turning at 2 s; analyze averages the angle over
the revolutions after the first). Writes OUT/repose.csv and OUT/repose-vs-friction.png.
"""
import argparse
import csv
import multiprocessing
import pathlib
import re

import tumble

ROOT = pathlib.Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "xu2010-fast" / "xu2010-fast-20rpm.toml"


def case_text(friction, duration):
    """The drum's case with the glass-glass friction and the duration replaced."""
    text = CASE.read_text()
    pair = re.compile(r'(materials = \["glass", "glass"\]\nfriction = )[0-9.eE+-]+')
    text, found = pair.subn(lambda m: f"{m.group(1)}{friction}", text)
    if found != 1:
        raise SystemExit(f"{CASE}: expected one glass-glass pair with its friction, found {found}")
    text, found = re.subn(r"(?m)^duration = [0-9.]+", f"duration = {duration}", text)
    if found != 1:
        raise SystemExit(f"{CASE}: expected one duration, found {found}")
    return text


def one(job):
    friction, duration, out = job
    folder = out / f"friction-{friction}"
    folder.mkdir(parents=True, exist_ok=True)
    case = folder.parent / f"friction-{friction}.toml"
    case.write_text(case_text(friction, duration))
    tumble.run(case, folder, threads=1, overwrite=True)
    repose = tumble.analyze(folder)["repose"]
    return friction, repose["mean_degrees"], repose["std_error_degrees"], len(repose["revolutions"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--frictions", type=float, nargs="+", default=[0.05, 0.15, 0.3, 0.5])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--processes", type=int, default=2)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [(mu, args.duration, args.out) for mu in args.frictions]
    with multiprocessing.Pool(args.processes) as pool:
        rows = sorted(pool.map(one, jobs))
    with open(args.out / "repose.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["friction", "repose_degrees", "std_error_degrees", "revolutions"])
        w.writerows(rows)
    for mu, angle, se, revs in rows:
        print(f"friction {mu:5.3f}: repose {angle:6.2f} +- {se:.2f} degrees ({revs} revolutions)")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise SystemExit("plotting needs matplotlib: pip install matplotlib (repose.csv is written)")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar([r[0] for r in rows], [r[1] for r in rows], yerr=[2 * r[2] for r in rows],
                marker="o", capsize=3)
    ax.set_xlabel("bead-bead friction coefficient")
    ax.set_ylabel("dynamic angle of repose (degrees)")
    ax.set_title(f"fast validation drum, 20 RPM, {args.duration:g} s runs (error bars: 2 SE)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out / "repose-vs-friction.png", dpi=120)


if __name__ == "__main__":
    main()
