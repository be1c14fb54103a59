"""A DDS participant that uses the daemon's topic names with a foreign type (a separate process).

Its type has a `uint8` field, which PyPI cyclonedds 11 announces as the XTypes kind TK_UINT8
(0x0D). Cyclone DDS 0.10, which the daemon uses, has no such kind: when the daemon resolves this
type through type lookup, the member's type cannot be built and, before the guard of
sim_server/transport/dds_type_guard.c, Cyclone dereferenced the missing member (SIGSEGV).
The participant both reads and writes each given topic, so the daemon meets it as the peer of its
writers and of its readers. Usage: hostile_type_participant.py --topic T [--topic T ...]
--seconds S; runs for S seconds writing a sample every 10 ms, then exits 0.
"""
import argparse
import time
from dataclasses import dataclass

from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic


@dataclass
class foreign_t(IdlStruct, typename="tunesim::foreign_t"):
    small: types.uint8
    tiny: types.int8
    values: types.sequence[types.uint8]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--topic", action="append", required=True)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--domain", type=int, default=0)
    args = ap.parse_args()
    dp = DomainParticipant(args.domain)
    endpoints = []
    for name in args.topic:
        topic = Topic(dp, name, foreign_t)
        endpoints.append((DataReader(dp, topic), DataWriter(dp, topic)))
    end = time.monotonic() + args.seconds
    n = 0
    while time.monotonic() < end:
        for _, writer in endpoints:
            writer.write(foreign_t(small=n % 256, tiny=-(n % 128), values=[1, 2, 3]))
        n += 1
        time.sleep(0.01)
    print(f"hostile participant: wrote {n} samples on {len(endpoints)} topics")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
