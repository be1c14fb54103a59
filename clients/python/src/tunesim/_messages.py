"""The lcm-gen Python types of msgs/*.lcm, channel names and request kinds.

The package ships the types as ``tunesim._lcm.tunesim`` (``lcm-gen --python --package-prefix
tunesim._lcm``, clients/python/cmake/lcm_types.cmake), because lcm-gen's own package name,
``tunesim``, is this package's. Running from the source tree, set ``TUNESIM_LCM_TYPES`` to a
directory that lcm-gen wrote that way (its ``tunesim/_lcm/tunesim/*.py``).
"""

from __future__ import annotations

import importlib
import os

import tunesim

_TYPE_NAMES = ("event_t", "events_t", "frame_request_t", "frame_t", "input_ack_t", "input_t", "reply_t",
               "request_t", "state_t", "status_t", "tuning_t", "wheel_t")


def _load_types():
    try:
        return importlib.import_module("tunesim._lcm.tunesim")
    except ImportError:
        pass
    extra = os.environ.get("TUNESIM_LCM_TYPES", "")
    if extra:
        # The generated modules import each other as tunesim._lcm.tunesim.X: let the package
        # find its _lcm subpackage in that directory too.
        pkg_dir = os.path.join(extra, "tunesim")
        if os.path.isdir(os.path.join(pkg_dir, "_lcm")) and pkg_dir not in tunesim.__path__:
            tunesim.__path__.append(pkg_dir)
        try:
            return importlib.import_module("tunesim._lcm.tunesim")
        except ImportError as e:
            raise ImportError(f"TUNESIM_LCM_TYPES = '{extra}' holds no lcm-gen types tunesim/_lcm/tunesim "
                              f"({e}); generate them with: lcm-gen --python --package-prefix tunesim._lcm "
                              f"--ppath '{extra}' msgs/*.lcm") from None
    raise ImportError("the LCM message types (tunesim._lcm) are not installed: install the package "
                      "(pip install ./clients/python), or generate them with lcm-gen --python "
                      "--package-prefix tunesim._lcm --ppath DIR msgs/*.lcm and set TUNESIM_LCM_TYPES=DIR")


types = _load_types()
for _name in _TYPE_NAMES:
    if not hasattr(types, _name):
        raise ImportError(f"tunesim._lcm.tunesim has no {_name}: the message types are older than this client")

event_t = types.event_t
events_t = types.events_t
frame_request_t = types.frame_request_t
frame_t = types.frame_t
input_ack_t = types.input_ack_t
input_t = types.input_t
reply_t = types.reply_t
request_t = types.request_t
state_t = types.state_t
status_t = types.status_t
tuning_t = types.tuning_t
wheel_t = types.wheel_t

DEFAULT_INSTANCE = "sim"
DEFAULT_LCM_GROUP = "udpm://239.255.76.67:7667"
DEFAULT_RECV_BUF_BYTES = 4 * 1024 * 1024


def channel(instance: str, name: str) -> str:
    """TUNESIM/<instance>/<NAME> (msgs/channels.hpp)."""
    return f"TUNESIM/{instance}/{name}"


def lcm_url_for_port(port: int) -> str:
    """udpm://239.255.76.67:<port>?ttl=0&recv_buf_size=<min(4 MB, net.core.rmem_max)>.

    As the daemon's and the CLI's default: host-local (ttl=0) with a receive buffer large
    enough that bursts are not lost; it must not exceed rmem_max, or LCM fails to start.
    """
    buf = DEFAULT_RECV_BUF_BYTES
    try:
        with open("/proc/sys/net/core/rmem_max") as f:
            rmem_max = int(f.read().strip())
        if 0 < rmem_max < buf:
            buf = rmem_max
    except (OSError, ValueError):
        pass
    return f"udpm://239.255.76.67:{port}?ttl=0&recv_buf_size={buf}"


def default_lcm_url() -> str:
    return lcm_url_for_port(7667)


def lcm_channel_regex(name: str) -> str:
    """LCM subscriptions are regular expressions: escape the metacharacters of an exact name."""
    meta = "\\^$.|?*+()[]{}"
    return "".join("\\" + c if c in meta else c for c in name)


# Request kinds (msgs/request_t.lcm) by the names the CLI prints them with.
KIND_NAMES = {
    request_t.PAUSE: "pause", request_t.PLAY: "play", request_t.STEP: "step", request_t.SET_RUN_MODE: "mode",
    request_t.RESET_CAR: "reset", request_t.GET_TUNING: "tune get", request_t.SET_TUNING: "tune set (file)",
    request_t.GET_STATUS: "status", request_t.HISTORY: "history", request_t.SNAPSHOT: "snapshot",
    request_t.REVERT: "revert", request_t.REPLAY: "replay", request_t.TAKEOVER: "takeover",
    request_t.CLEAR_HISTORY: "clear-history", request_t.SAVE: "save", request_t.LOAD: "load",
    request_t.SET_TUNING_VALUES: "tune set (values)", request_t.RUN_MANOEUVRE: "manoeuvre",
}


def kind_name(kind: int) -> str:
    return KIND_NAMES.get(kind, f"kind {kind}")
