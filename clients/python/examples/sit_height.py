"""How high does the car sit with new wheels? For the default wheel mass and a new one: let the
car settle on flat ground (tunesim.Sim) and read its centre-of-mass height and strut lengths, and
run the settle manoeuvre (a 5 cm drop) for the sit-height error, settle time and overshoot.

    python clients/python/examples/sit_height.py --wheel-mass-kg 18
"""

import argparse

import tunesim


def settled(wheel_mass_kg: float, tuning) -> tuple[float, float]:
    """(centre-of-mass height, mean strut length) after 4 s at rest on flat ground."""
    sim = tunesim.Sim("flat", tuning, body__wheel_mass_kg=wheel_mass_kg)
    sim.step(4000)
    s = sim.state()
    return float(s["position_m"][2]), float(s["suspension_length_m"].mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wheel-mass-kg", type=float, default=18.0)
    ap.add_argument("--tuning", default=None, help="a tuning file or shipped name (default: the built-in defaults)")
    args = ap.parse_args()

    default_mass = tunesim.parameter("body.wheel_mass_kg")["default"]
    print(f"{'wheel mass':>10} {'body height':>12} {'strut':>10} {'sit error':>10} {'settle':>8} {'overshoot':>10}")
    for wheel_mass in (default_mass, args.wheel_mass_kg):
        height_m, strut_m = settled(wheel_mass, args.tuning)
        m = tunesim.evaluate("settle", args.tuning, body__wheel_mass_kg=wheel_mass)["metrics"]
        print(f"{wheel_mass:>7.1f} kg {height_m * 1000:>9.2f} mm {strut_m * 1000:>7.2f} mm "
              f"{m['sit_height_error_m'] * 1e6:>7.3f} um {m['settle_time_s']:>6.3f} s {m['overshoot_m'] * 1000:>7.2f} mm")
    print("body height: centre of mass above the ground; strut: mean suspension length (the tuning's\n"
          "grounded_length_m is what the solver aims at: the springs carry the body, the tyres the wheels too)")


if __name__ == "__main__":
    main()
