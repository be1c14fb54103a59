"""A plain Cyclone DDS Python subscriber reads STATE fields from a running tunesim-server.

Nothing of tunesim is imported: the types are what `idlc -l py` made of the IDL that the build
generates from msgs/*.lcm, the DDS library is PyPI's cyclonedds, and the only configuration is
the shipped data/dds/cyclonedds-loopback.xml (CYCLONEDDS_URI). The daemon runs with
--transport dds and its built-in host-local configuration (the same file's content).

Checks, from first principles: ticks strictly increase across samples; sim_time_s equals
tick * tick_dt_s with the default 1 ms step; every wheel of the car standing on the gym track
has its suspension compression strictly between fully extended (0) and the bump stop (1);
the speed is a finite number >= 0 (it is a vector's length).
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

from _process import stop_process


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True)
    ap.add_argument("--types", required=True, help="directory holding the idlc -l py package 'tunesim'")
    ap.add_argument("--config", required=True, help="the shipped cyclonedds-loopback.xml")
    ap.add_argument("--domain", type=int, default=48)
    args = ap.parse_args()

    instance = "pydds"
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ)
        env.pop("CYCLONEDDS_URI", None)  # the daemon: its built-in host-local configuration
        env["XDG_CONFIG_HOME"] = os.path.join(tmp, "config")
        env["XDG_DATA_HOME"] = os.path.join(tmp, "data")
        log = open(os.path.join(tmp, "server.log"), "w")
        server = subprocess.Popen(
            [args.server, "--transport", "dds", "--dds-domain", str(args.domain), "--instance", instance,
             "--key-file", os.path.join(tmp, "key"), "--render", "false"],
            env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            return subscribe(args, instance)
        finally:
            stop_process(server)
            log.close()
            with open(os.path.join(tmp, "server.log")) as f:
                tail = f.read()[-2000:]
            if server.returncode not in (0, -15):
                print("server exited with", server.returncode, "\n", tail)


def subscribe(args, instance) -> int:
    os.environ["CYCLONEDDS_URI"] = "file://" + os.path.abspath(args.config)
    sys.path.insert(0, args.types)
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration
    import tunesim  # the idlc -l py package

    dp = DomainParticipant(args.domain)
    topic = Topic(dp, f"TUNESIM/{instance}/STATE", tunesim.state_t)
    reader = DataReader(dp, topic)
    samples = []
    deadline = time.monotonic() + 60  # the daemon's start and discovery, on a busy machine
    while len(samples) < 20 and time.monotonic() < deadline:
        for s in reader.take(N=50):
            samples.append(s)
        time.sleep(0.02)
    print(f"typed STATE samples: {len(samples)}")
    if len(samples) < 20:
        print("FAIL: fewer than 20 STATE samples in 60 s")
        return 1
    last = samples[-1]
    print(f"tick {last.tick}  sim_time_s {last.sim_time_s}  speed_m_per_s {last.speed_m_per_s}  "
          f"wheels[0].suspension_compression {last.wheels[0].suspension_compression}")
    failures = []
    ticks = [s.tick for s in samples]
    if any(b <= a for a, b in zip(ticks, ticks[1:])):
        failures.append(f"ticks not increasing: {ticks}")
    if last.tick_dt_s != 0.001:
        failures.append(f"tick_dt_s = {last.tick_dt_s}, want 0.001")
    if abs(last.sim_time_s - last.tick * last.tick_dt_s) > 1e-9:
        failures.append(f"sim_time_s = {last.sim_time_s} != tick * dt = {last.tick * last.tick_dt_s}")
    for i, w in enumerate(last.wheels):
        if not 0.0 < w.suspension_compression < 1.0:
            failures.append(f"wheels[{i}].suspension_compression = {w.suspension_compression} not in (0, 1)")
    if not (math.isfinite(last.speed_m_per_s) and last.speed_m_per_s >= 0.0):
        failures.append(f"speed_m_per_s = {last.speed_m_per_s}")
    if len(last.auth_tag) != 32 or not any(last.auth_tag):
        failures.append("auth_tag missing")
    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("OK: STATE fields read over typed DDS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
