"""The dashboard's HTTP authentication: a secret token, given once in the URL (``?token=``, as
Jupyter does) and then kept in a cookie.

On 127.0.0.1 the token is random per start and printed. Exposed with ``--host`` the token is
derived from the daemon's key file, HMAC-SHA256(key, "tunesim-dashboard-token"), so the page
asks for exactly what the daemon's control asks for: whoever holds the key file (copied to
another host, as for the CLI) can compute it with ``tunesim-dashboard --print-token``, and
nobody else can.
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import secrets
from typing import Optional

COOKIE = "tunesim_dashboard_token"
_TOKEN_CONTEXT = b"tunesim-dashboard-token"


def random_token() -> str:
    return secrets.token_hex(24)


def key_token(key: bytes) -> str:
    return hmac.new(key, _TOKEN_CONTEXT, hashlib.sha256).hexdigest()


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def token_matches(expected: str, given: Optional[str]) -> bool:
    # Constant time, so the comparison does not tell how many leading characters were right.
    return bool(given) and hmac.compare_digest(expected.encode(), given.encode())
