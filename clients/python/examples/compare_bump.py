"""Two tunings over the 10 cm bump at 20 m/s, side by side: metrics with the difference, and the
suspension compression of the front-left wheel over time (PNG with --plot, needs matplotlib).

    python clients/python/examples/compare_bump.py data/tunings/default.toml data/tunings/soft.toml --plot bump.png
"""

import argparse
import math

import tunesim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tuning_a", nargs="?", default="default")
    ap.add_argument("tuning_b", nargs="?", default="soft")
    ap.add_argument("--plot", help="write the compression overlay to this PNG")
    args = ap.parse_args()

    a, b = tunesim.evaluate_many([("bump", args.tuning_a), ("bump", args.tuning_b)], telemetry_rate_hz=200)
    print(f"{'metric':<32} {args.tuning_a:>14} {args.tuning_b:>14} {'b - a':>12}")
    for name, va in a["metrics"].items():
        vb = b["metrics"][name]
        diff = vb - va if math.isfinite(va) and math.isfinite(vb) else math.nan
        print(f"{name:<32} {va:>14.6g} {vb:>14.6g} {diff:>12.4g}")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 3.5))
        for label, r in ((args.tuning_a, a), (args.tuning_b, b)):
            t = r["telemetry"]
            ax.plot(t["t_s"], t["compression_fraction"][:, 0], label=label)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("front-left compression (fraction of travel)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)
        print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
