"""Calibrating bead-bead friction and rolling friction against the angle of repose, as EDEM
sells it (issue 25, item 4): the fast validation drum run once per point of the grid, in
parallel processes, each run's dynamic angle of repose read by tumble.analyze, and the angle
plotted against friction, one line per rolling friction.

    pip install ./python matplotlib
    python3 examples/python/calibrate_friction.py --out runs/calibration \
        --frictions 0.05 0.15 0.3 0.5 --duration 6 --processes 2
    python3 examples/python/calibrate_friction.py --out runs/calibration-rolling \
        --frictions 0.15 0.3 0.5 --rolling 0 0.05 0.1 --duration 6 --processes 2

Each run is cases/xu2010-fast/xu2010-fast-20rpm.toml with its glass-glass friction replaced
and its duration shortened (the drum starts turning at 2 s; analyze averages the angle over
the revolutions after the first). With --rolling, the case gains LIGGGHTS's epsd2 rolling
resistance (a rolling spring k_t R*^2 limited at mu_r R* f_n) with the given glass-glass
rolling friction mu_r (glass-perspex none). Writes OUT/repose.csv and OUT/repose-vs-friction.png.
"""
import argparse
import csv
import multiprocessing
import pathlib
import re

import tumble

ROOT = pathlib.Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "xu2010-fast" / "xu2010-fast-20rpm.toml"


def case_text(friction, duration, rolling=None):
    """The drum's case with the glass-glass friction and the duration replaced, and with
    rolling resistance of glass-glass rolling friction `rolling` unless None."""
    text = CASE.read_text()
    pair = re.compile(r'(materials = \["glass", "glass"\]\nfriction = )[0-9.eE+-]+')
    text, found = pair.subn(lambda m: f"{m.group(1)}{friction}", text)
    if found != 1:
        raise SystemExit(f"{CASE}: expected one glass-glass pair with its friction, found {found}")
    text, found = re.subn(r"(?m)^duration = [0-9.]+", f"duration = {duration}", text)
    if found != 1:
        raise SystemExit(f"{CASE}: expected one duration, found {found}")
    if rolling is not None:
        text, found = re.subn(r'(?m)^(history = "vector".*)$', r'\1\nrolling = "epsd2"', text)
        if found != 1:
            raise SystemExit(f"{CASE}: expected one history line in [model], found {found}")
        for pair, mu_r in (("glass", rolling), ("perspex", 0.0)):
            key = re.compile(rf'(materials = \["glass", "{pair}"\]\n)')
            text, found = key.subn(lambda m: f"{m.group(1)}rolling_friction = {mu_r}\n", text)
            if found != 1:
                raise SystemExit(f"{CASE}: expected one glass-{pair} pair, found {found}")
    return text


def one(job):
    """Runs one friction value (unless `reuse` and its run is complete) and reads its angle:
    the mean over the window, its standard error over revolutions when there are several,
    and the spread of the snapshots (correlated, so no error of the mean by itself)."""
    friction, rolling, duration, out, reuse = job
    name = f"friction-{friction}" + ("" if rolling is None else f"-rolling-{rolling}")
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    case = folder.parent / f"{name}.toml"
    case.write_text(case_text(friction, duration, rolling))
    if not (reuse and (folder / "final.csv").is_file()):
        tumble.run(case, folder, threads=1, overwrite=True)
    r = tumble.analyze(folder)["repose"]
    return (friction, rolling, r["mean_degrees"], r["std_error_degrees"],
            r["snapshot_std_dev_degrees"], len(r["revolutions"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--frictions", type=float, nargs="+", default=[0.05, 0.15, 0.3, 0.5])
    parser.add_argument("--rolling", type=float, nargs="+", default=None,
                        help="glass-glass rolling frictions (epsd2); default: no rolling model")
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--reuse", action="store_true", help="analyse finished runs again")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rollings = args.rolling or [None]
    jobs = [(mu, mu_r, args.duration, args.out, args.reuse)
            for mu_r in rollings for mu in args.frictions]
    with multiprocessing.Pool(args.processes) as pool:
        rows = sorted(pool.map(one, jobs), key=lambda r: (r[1] or 0.0, r[0]))
    with open(args.out / "repose.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["friction", "rolling_friction", "repose_degrees", "std_error_degrees",
                    "snapshot_std_dev_degrees", "revolutions"])
        w.writerows(rows)
    for mu, mu_r, angle, se, spread, revs in rows:
        error = f"+- {se:.2f} (SE)" if se is not None else "(one revolution: no standard error)"
        rolling = "" if mu_r is None else f", rolling {mu_r:5.3f}"
        print(f"friction {mu:5.3f}{rolling}: repose {angle:6.2f} {error}, snapshots spread "
              f"{spread:.2f} degrees, {revs} revolution(s)")
    with_se = all(r[3] is not None for r in rows)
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
    for mu_r in rollings:
        line = [r for r in rows if r[1] == mu_r]
        bars = [2 * r[3] for r in line] if with_se else [r[4] for r in line]
        label = "no rolling resistance" if mu_r is None else f"rolling friction {mu_r:g}"
        ax.errorbar([r[0] for r in line], [r[2] for r in line], yerr=bars, marker="o",
                    capsize=3, label=label)
    if args.rolling:
        ax.legend(fontsize=8)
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
