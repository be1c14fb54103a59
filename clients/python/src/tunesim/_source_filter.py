"""Host-local reception for LCM's UDP multicast provider, as sim_server/transport/lcm_source_filter.cpp.

LCM binds its receive socket to the group's port on every interface, so a unicast datagram
from another host to this host's address reaches it. restrict_to_local_sources() finds that
socket (the AF_INET UDP socket of this process bound to the URL's port, via /proc/self/fd and
getsockname) and attaches a classic BPF socket filter that accepts only IPv4 sources that are
addresses of this host: 127.0.0.0/8, the interface addresses getifaddrs() reports at that
moment, and 0.0.0.0 (local multicast on a loopback-only route carries no source address; the
kernel drops that source arriving from a real interface).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import socket
from urllib.parse import parse_qs, urlsplit

_SO_ATTACH_FILTER = 26
_SKF_NET_OFF = -0x100000
_BPF_LD_W_ABS = 0x00 | 0x00 | 0x20  # BPF_LD | BPF_W | BPF_ABS
_BPF_JEQ_K = 0x05 | 0x10 | 0x00     # BPF_JMP | BPF_JEQ | BPF_K
_BPF_AND_K = 0x04 | 0x50 | 0x00     # BPF_ALU | BPF_AND | BPF_K
_BPF_RET_K = 0x06 | 0x00            # BPF_RET | BPF_K
_MAX_ADDRESSES = 200                # BPF jump offsets are 8 bits


class _SockFilter(ctypes.Structure):
    _fields_ = [("code", ctypes.c_uint16), ("jt", ctypes.c_uint8), ("jf", ctypes.c_uint8), ("k", ctypes.c_uint32)]


class _SockFprog(ctypes.Structure):
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.POINTER(_SockFilter))]


class _SockaddrIn(ctypes.Structure):
    _fields_ = [("family", ctypes.c_ushort), ("port", ctypes.c_uint16), ("addr", ctypes.c_uint8 * 4)]


class _Ifaddrs(ctypes.Structure):
    pass


_Ifaddrs._fields_ = [("next", ctypes.POINTER(_Ifaddrs)), ("name", ctypes.c_char_p), ("flags", ctypes.c_uint),
                     ("addr", ctypes.c_void_p), ("netmask", ctypes.c_void_p), ("ifu", ctypes.c_void_p),
                     ("data", ctypes.c_void_p)]


def udpm_url_port(url: str) -> int:
    """Port of a udpm:// URL (default 7667); -1 for other providers or an unparsable port."""
    if not url.startswith("udpm://"):
        return -1
    host = url[len("udpm://"):].split("?", 1)[0]
    if ":" not in host:
        return 7667
    text = host.rsplit(":", 1)[1]
    return int(text) if text.isdigit() and 1 <= int(text) <= 65535 else -1


def udpm_url_leaves_host(url: str) -> bool:
    """True for udpm:// URLs whose ttl is > 0 (they send beyond this host)."""
    if not url.startswith("udpm://"):
        return False
    ttl = parse_qs(urlsplit(url).query).get("ttl", ["0"])[0]
    try:
        return int(ttl) > 0
    except ValueError:
        return False


def local_ipv4_addresses() -> list[int]:
    """This host's IPv4 interface addresses (host byte order), the loopback range left out."""
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    head = ctypes.POINTER(_Ifaddrs)()
    if libc.getifaddrs(ctypes.byref(head)) != 0:
        return []
    out: list[int] = []
    try:
        node = head
        while node:
            a = node.contents
            if a.addr:
                sin = _SockaddrIn.from_address(a.addr)
                if sin.family == socket.AF_INET:
                    value = int.from_bytes(bytes(sin.addr), "big")
                    if value >> 24 != 127 and value not in out and len(out) < _MAX_ADDRESSES:
                        out.append(value)
            node = a.next
    finally:
        libc.freeifaddrs(head)
    return out


def _program(addresses: list[int]) -> list[tuple[int, int, int, int]]:
    """Accept when the IPv4 source (network header offset 12) is one of addresses or in 127/8."""
    addrs = [0] + addresses
    n = len(addrs)
    prog = [(_BPF_LD_W_ABS, 0, 0, (_SKF_NET_OFF + 12) & 0xFFFFFFFF)]
    for i, a in enumerate(addrs):  # insn 1 + i; accept is insn n + 4
        prog.append((_BPF_JEQ_K, n + 2 - i, 0, a))
    prog.append((_BPF_AND_K, 0, 0, 0xFF000000))
    prog.append((_BPF_JEQ_K, 1, 0, 0x7F000000))
    prog.append((_BPF_RET_K, 0, 0, 0))           # drop
    prog.append((_BPF_RET_K, 0, 0, 0xFFFFFFFF))  # accept the whole datagram
    return prog


def restrict_to_local_sources(port: int) -> str:
    """Attaches the filter to every UDP socket of this process bound to port; "" on success
    (at least one socket), else why not."""
    prog = _program(local_ipv4_addresses())
    filters = (_SockFilter * len(prog))(*[_SockFilter(code, jt, jf, k) for code, jt, jf, k in prog])
    fprog = _SockFprog(len(prog), ctypes.cast(filters, ctypes.POINTER(_SockFilter)))
    attached, error = 0, ""
    for name in os.listdir("/proc/self/fd"):
        try:
            dup = os.dup(int(name))  # a duplicate: the filter applies to the socket itself
        except (ValueError, OSError):
            continue  # closed since listed
        try:
            s = socket.socket(fileno=dup)
        except OSError:
            os.close(dup)
            continue  # not a socket
        try:
            if s.family != socket.AF_INET or s.type != socket.SOCK_DGRAM or s.getsockname()[1] != port:
                continue
            s.setsockopt(socket.SOL_SOCKET, _SO_ATTACH_FILTER, bytes(fprog))
            attached += 1
        except OSError as e:
            error = f"SO_ATTACH_FILTER failed: {e.strerror}"
        finally:
            s.close()
    del filters  # the kernel copied the program during setsockopt
    if attached:
        return ""
    return error or f"no UDP socket bound to port {port} found"
