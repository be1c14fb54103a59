"""The daemon survives a DDS participant with a foreign type on its topics, and keeps serving.

A second process (hostile_type_participant.py, PyPI cyclonedds 11) reads and writes the
daemon's topics STATE, INPUT, REQUEST and INPUT_ACK with a type whose members are XTypes kinds
that the daemon's Cyclone DDS 0.10 does not know (uint8, int8). The daemon resolves that type by
type lookup; before sim_server/transport/dds_type_guard.c it crashed with SIGSEGV within a
second. Checks: Cyclone met the foreign type (its log says "invalid type object", so the
fault path really ran); the daemon is still running afterwards; a good client (the `tunesim`
CLI over DDS) gets two STATUS answers 1 s apart whose ticks advanced by at least 300 (1 kHz
loop; a stalled loop would not); and an input it sends is acknowledged.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from _process import stop_process


def cli(args, tmp, *cmd):
    out = subprocess.run(
        [args.cli, "--transport", "dds", "--dds-domain", str(args.domain), "--instance", "hostile",
         "--key-file", os.path.join(tmp, "key"), "--json", *cmd],
        capture_output=True, text=True, timeout=60)
    try:
        return json.loads(out.stdout)
    except json.JSONDecodeError:
        return {"ok": False, "error": out.stdout + out.stderr}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True)
    ap.add_argument("--cli", required=True)
    ap.add_argument("--config", required=True, help="the shipped cyclonedds-loopback.xml")
    ap.add_argument("--domain", type=int, default=49)
    args = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ)
        env.pop("CYCLONEDDS_URI", None)  # daemon and CLI: their built-in host-local configuration
        env["XDG_CONFIG_HOME"] = os.path.join(tmp, "config")
        env["XDG_DATA_HOME"] = os.path.join(tmp, "data")
        log_path = os.path.join(tmp, "server.log")
        log = open(log_path, "w")
        server = subprocess.Popen(
            [args.server, "--transport", "dds", "--dds-domain", str(args.domain), "--instance", "hostile",
             "--key-file", os.path.join(tmp, "key"), "--render", "false"],
            env=env, stdout=log, stderr=subprocess.STDOUT)
        failures = []
        try:
            deadline = time.monotonic() + 30  # the daemon creates the key file, then starts
            while time.monotonic() < deadline and "started:" not in open(log_path).read():
                time.sleep(0.1)
            first = cli(args, tmp, "status")  # the daemon is up and serving before the attack
            if not first.get("ok"):
                failures.append(f"no status before the foreign participant: {first}")
            hostile_env = dict(env, CYCLONEDDS_URI="file://" + os.path.abspath(args.config))
            topics = [a for t in ("STATE", "INPUT", "REQUEST", "INPUT_ACK") for a in ("--topic", f"TUNESIM/hostile/{t}")]
            hostile = subprocess.run(
                [sys.executable, os.path.join(here, "hostile_type_participant.py"), "--domain", str(args.domain),
                 "--seconds", "4", *topics], env=hostile_env, capture_output=True, text=True, timeout=120)
            if hostile.returncode != 0:
                failures.append(f"the foreign participant failed: {hostile.stdout}{hostile.stderr}")
            time.sleep(1.0)
            if server.poll() is not None:
                failures.append(f"the daemon died with exit status {server.returncode} (SIGSEGV is -11)")
            else:
                a = cli(args, tmp, "status")
                time.sleep(1.0)
                b = cli(args, tmp, "status")
                if not (a.get("ok") and b.get("ok")):
                    failures.append(f"status after the foreign participant failed: {a} {b}")
                else:
                    ticks = b["result"]["tick"] - a["result"]["tick"]
                    if ticks < 300:
                        failures.append(f"the loop advanced {ticks} ticks in 1 s of wall time (>= 300 expected)")
                ack = cli(args, tmp, "input", "--throttle", "0.3")
                if not ack.get("ok"):
                    failures.append(f"an input after the foreign participant was not acknowledged: {ack}")
            if server.poll() is not None and not failures:
                failures.append(f"the daemon died with exit status {server.returncode}")
        finally:
            stop_process(server)
            log.close()
        with open(log_path) as f:
            text = f.read()
        if "invalid type object" not in text:
            failures.append("Cyclone never logged 'invalid type object': the foreign type was not resolved, "
                            "so this test did not exercise the fault")
        for msg in failures:
            print("FAIL:", msg)
        if failures:
            print("server log tail:\n", text[-3000:])
            return 1
        print("ok: the daemon survived the foreign type and kept serving")
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
