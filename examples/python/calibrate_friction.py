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
    """Runs one friction value (unless `reuse` and its run is complete) and reads its angle:
    the mean over the window, its standard error over revolutions when there are several,
    and the spread of the snapshots (correlated, so no error of the mean by itself)."""
    friction, duration, out, reuse = job
    folder = out / f"friction-{friction}"
    folder.mkdir(parents=True, exist_ok=True)
    case = folder.parent / f"friction-{friction}.toml"
    case.write_text(case_text(friction, duration))
    if not (reuse and (folder / "final.csv").is_file()):
        tumble.run(case, folder, threads=1, overwrite=True)
    r = tumble.analyze(folder)["repose"]
    return (friction, r["mean_degrees"], r["std_error_degrees"], r["snapshot_std_dev_degrees"],
            len(r["revolutions"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--frictions", type=float, nargs="+", default=[0.05, 0.15, 0.3, 0.5])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--reuse", action="store_true", help="analyse finished runs again")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [(mu, args.duration, args.out, args.reuse) for mu in args.frictions]
    with multiprocessing.Pool(args.processes) as pool:
        rows = sorted(pool.map(one, jobs))
    with open(args.out / "repose.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["friction", "repose_degrees", "std_error_degrees", "snapshot_std_dev_degrees",
                    "revolutions"])
        w.writerows(rows)
    for mu, angle, se, spread, revs in rows:
        error = f"+- {se:.2f} (SE)" if se is not None else "(one revolution: no standard error)"
        print(f"friction {mu:5.3f}: repose {angle:6.2f} {error}, snapshots spread {spread:.2f} "
              f"degrees, {revs} revolution(s)")
    with_se = all(r[2] is not None for r in rows)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise SystemExit("plotting needs matplotlib: pip install matplotlib (repose.csv is written)")
    fig, ax = plt.subplots(figsize=(6, 4))
    # Two standard errors over revolutions; with a single revolution, the snapshots' spread
    # (one standard deviation, which says how much the surface moves, not how well the mean
    # is known).
    bars = [2 * r[2] for r in rows] if with_se else [r[3] for r in rows]
    ax.errorbar([r[0] for r in rows], [r[1] for r in rows], yerr=bars, marker="o", capsize=3)
    ax.set_xlabel("bead-bead friction coefficient")
    ax.set_ylabel("dynamic angle of repose (degrees)")
    what = "2 SE over revolutions" if with_se else "1 SD of the snapshots, one revolution"
    ax.set_title(f"fast validation drum, 20 RPM, {args.duration:g} s runs\n(bars: {what})",
                 fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out / "repose-vs-friction.png", dpi=120)


if __name__ == "__main__":
    main()
