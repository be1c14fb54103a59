#!/usr/bin/env python3
"""Drive a running tunesim-server from Python: pause it, hold the throttle, step an exact number
of ticks, read the state as NumPy arrays, retune the damping and fetch a frame.

    build/bin/tunesim-server &
    python clients/python/examples/drive_daemon.py --ticks 2000 --frame car.png
"""

from __future__ import annotations

import argparse

import numpy as np

import tunesim.client as tc


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lcm-url", help="LCM URL (default: the daemon's host-local default)")
    ap.add_argument("--instance", default="sim", help="server instance (--instance of the daemon)")
    ap.add_argument("--key-file", help="the daemon's key file (default ~/.config/tunesim/key)")
    ap.add_argument("--timeout", type=float, default=5.0, help="seconds to wait for each answer")
    ap.add_argument("--ticks", type=int, default=2000, help="ticks to drive, [1, 1000000]")
    ap.add_argument("--throttle", type=float, default=0.6, help="throttle held while driving, [0, 1]")
    ap.add_argument("--damping", type=float, default=None, help="suspension.damping_factor to set first, [0, 1]")
    ap.add_argument("--frame", help="save a chase-camera frame of the end state to this PNG file")
    args = ap.parse_args()

    with tc.Client(args.lcm_url, args.instance, key_file=args.key_file, timeout_s=args.timeout) as c:
        status = c.status()
        print(f"connected: instance '{status['instance']}' at tick {status['tick']}, auth {status['auth_mode']}")
        c.pause()
        if args.damping is not None:
            rev = c.tune_set({"suspension.damping_factor": args.damping})["revision"]
            print(f"tuning revision {rev}: suspension.damping_factor = {args.damping}")
        ack = c.send_input(throttle=args.throttle, steer=0.0)
        print(f"input acknowledged for tick {ack.applied_tick}")

        # Record the suspension compression of every STATE published while stepping.
        compression = []
        with c.states() as stream:
            r = c.step(args.ticks, timeout_s=max(60.0, args.timeout))
            end_tick = r.payload["to_tick"]
            for s in stream:
                compression.append(s.wheels.suspension_compression)
                if s.tick >= end_tick:
                    break
        c.send_input(throttle=0.0, brake=1.0)
        s = c.latest_state()
        history = np.array(compression)
        print(f"ticks {r.payload['count']}: now at tick {s.tick}, x = {s.position_m[0]:.2f} m, "
              f"speed {s.speed_m_per_s:.2f} m/s, gear {s.gear}")
        print("max compression per wheel (FL FR RL RR):", np.round(history.max(axis=0), 3))
        if args.frame:
            f = c.frame(640, 360, "chase", timeout_s=max(30.0, args.timeout))
            with open(args.frame, "wb") as out:
                out.write(f.png)
            print(f"frame of tick {f.tick} ({f.image.shape[1]}x{f.image.shape[0]}) saved to {args.frame}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
