#!/usr/bin/env python3
"""A renderer process that misbehaves, for render_process_test: it answers SETUP with a good
READY and then each JOB as TUNESIM_FAKE_RENDERER_MODE says:
  wrong-size  a RESULT of 8x8 RGBA whatever was asked
  unknown-id  a RESULT for a request id that was never sent
  garbage     bytes that are no message header
  exit        nothing: it exits with status 3
"""
import os
import socket
import struct
import sys

mode = os.environ.get("TUNESIM_FAKE_RENDERER_MODE", "wrong-size")
fd = int(sys.argv[sys.argv.index("--socket-fd") + 1])
sock = socket.socket(fileno=fd)


def read_exact(n):
    out = b""
    while len(out) < n:
        got = sock.recv(n - len(out))
        if not got:
            sys.exit(0)
        out += got
    return out


def read_message():
    kind, n = struct.unpack("<BI", read_exact(5))
    return kind, read_exact(n)


def send(kind, body):
    sock.sendall(struct.pack("<BI", kind, len(body)) + body)


kind, body = read_message()
version, world_bytes = struct.unpack_from("<IQ", body, 0)
send(2, struct.pack("<IQI", version, world_bytes, 0))  # READY, no error
while True:
    kind, body = read_message()
    (request_id,) = struct.unpack_from("<Q", body, 0)
    if mode == "exit":
        sys.exit(3)
    if mode == "garbage":
        sock.sendall(b"\xff" * 64)
        continue
    rid = request_id + 1000 if mode == "unknown-id" else request_id
    pixels = b"\0" * (8 * 8 * 4)
    result = struct.pack("<QBI", rid, 1, 0) + struct.pack("<QiiBd", 0, 8, 8, 1, 1.0) + struct.pack("<I", len(pixels)) + pixels
    send(4, result)
