"""The threshold window (docs/safety.md) from Python: the clamped-hand sweep
over the contact threshold, its detection delay and the force the hand then
holds, as a table, and as a plot when matplotlib is installed.

    PYTHONPATH=build/python python3 examples/python/threshold_window.py [--jobs 2] [--out DIR]
"""
import argparse
import pathlib
import sys

import seabed

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", default=str(ROOT / "assets/sweeps/threshold_window_hand.json"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", default="out/threshold_window_py")
    parser.add_argument("--plot", default="threshold_window.png", help="the figure's file (with matplotlib)")
    args = parser.parse_args()

    code, rows = seabed.sweep(args.sweep, jobs=args.jobs, out=args.out)
    print(f"{'threshold [N]':>14} {'delay [ms]':>11} {'before [N]':>11} {'held [N]':>9}  verdict")
    for r in rows:
        delay = r["detection.detection_delay_s"]
        print(f"{r['control.contact_threshold_N']:>14} {1e3 * delay if delay >= 0 else float('nan'):>11.1f} "
              f"{r['detection.peak_force_before_detection_N']:>11.1f} {r['safety.quasi_static_force_N']:>9.1f}  "
              f"{r['iso_verdict']}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib is not installed: no plot)")
        return code
    thresholds = [r["control.contact_threshold_N"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(thresholds, [r["detection.peak_force_before_detection_N"] for r in rows], "o-",
            label="force before detection")
    ax.plot(thresholds, [r["safety.quasi_static_force_N"] for r in rows], "s-", label="clamping force held")
    ax.set_xlabel("contact threshold [N]")
    ax.set_ylabel("force on the hand [N]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.plot)
    print(f"plot in {args.plot}")
    return code


if __name__ == "__main__":
    sys.exit(main())
