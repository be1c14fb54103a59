"""How high does the car sit with new wheels? Solve the tuning for a wheel mass, drop the car
from 5 cm above rest (the settle manoeuvre) and report the sit height it settles at.

    python examples/sit_height.py --wheel-mass-kg 18
"""

import argparse

import tunesim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wheel-mass-kg", type=float, default=18.0)
    ap.add_argument("--tuning", default=None, help="a tuning file (default: the built-in defaults)")
    args = ap.parse_args()

    grounded = tunesim.parameter("suspension.grounded_length_m")["default"]
    print(f"{'wheel mass':>12} {'sit height error':>18} {'settle time':>12} {'overshoot':>10}")
    for wheel_mass in (tunesim.parameter("body.wheel_mass_kg")["default"], args.wheel_mass_kg):
        r = tunesim.evaluate("settle", args.tuning, body__wheel_mass_kg=wheel_mass)
        m = r["metrics"]
        print(f"{wheel_mass:>9.1f} kg {m['sit_height_error_m'] * 1000:>15.3f} mm {m['settle_time_s']:>10.3f} s "
              f"{m['overshoot_m'] * 1000:>7.2f} mm")
    print(f"(sit height error: mean suspension length at rest minus grounded_length_m = {grounded} m)")


if __name__ == "__main__":
    main()
