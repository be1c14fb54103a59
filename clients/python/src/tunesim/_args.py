"""Client-side checks and encoding of what a user asks for: input values, frame requests,
tuning key=value text. Ranges follow msgs/*.lcm; every error names the field, the value and
the allowed range, as the daemon's do."""

from __future__ import annotations

import io
import math
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _messages as m
from ._results import TunesimError


def _const(cls, name: str, fallback):
    # The wire limits are constants of the schemas (msgs/*.lcm) in newer types; the same values
    # as the daemon's validation before them.
    return getattr(cls, name, fallback)


STEP_COUNT_RANGE = (1, _const(m.request_t, "MAX_STEP_COUNT", 1_000_000))
FACTOR_RANGE = (_const(m.request_t, "MIN_SPEED_FACTOR", 0.01), _const(m.request_t, "MAX_SPEED_FACTOR", 100.0))
MAX_TEXT_BYTES = _const(m.request_t, "MAX_TEXT_BYTES", 1 << 20)
MAX_CLIENT_ID_CHARS = _const(m.request_t, "MAX_CLIENT_ID_CHARS", 64)
FRAME_WIDTH_RANGE = (_const(m.frame_request_t, "MIN_WIDTH", 16), _const(m.frame_request_t, "MAX_WIDTH", 1920))
FRAME_HEIGHT_RANGE = (_const(m.frame_request_t, "MIN_HEIGHT", 16), _const(m.frame_request_t, "MAX_HEIGHT", 1080))
CAMERAS = {"chase": m.frame_request_t.CAMERA_CHASE, "orbit": m.frame_request_t.CAMERA_ORBIT,
           "top": m.frame_request_t.CAMERA_TOP_DOWN, "top-down": m.frame_request_t.CAMERA_TOP_DOWN,
           "free": m.frame_request_t.CAMERA_FREE}
FORMATS = {"png": m.frame_request_t.FORMAT_PNG, "rgba": m.frame_request_t.FORMAT_RAW_RGBA}
RUN_MODES = {"realtime": m.request_t.MODE_REALTIME, "factor": m.request_t.MODE_FACTOR, "max": m.request_t.MODE_MAX}
EVENTS = {"reset_car": m.input_t.EVENT_RESET_CAR, "shift_up": m.input_t.EVENT_SHIFT_UP,
          "shift_down": m.input_t.EVENT_SHIFT_DOWN, "toggle_auto_gearbox": m.input_t.EVENT_TOGGLE_AUTO_GEARBOX}
MAX_EVENTS_PER_INPUT = _const(m.input_t, "MAX_EVENTS", 16)


def _number_text(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 2**63 else repr(float(x))


def check_range(field_name: str, value: Any, lo: float, hi: float, unit: str = "") -> None:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            and lo <= value <= hi):
        raise ValueError(f"{field_name} = {value!r} out of range [{_number_text(lo)}, {_number_text(hi)}]{unit}")


def check_text(field_name: str, text: str) -> None:
    n = len(text.encode("utf-8"))
    if n > MAX_TEXT_BYTES:
        raise ValueError(f"{field_name} is {n} bytes, allowed [0, {MAX_TEXT_BYTES}]")


def check_int(field_name: str, value: Any, lo: int, hi: int) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise ValueError(f"{field_name} = {value!r} is not an integer (allowed range [{lo}, {hi}])")
    check_range(field_name, int(value), lo, hi)
    return int(value)


def build_input(client_id: str, throttle, brake, steer, handbrake, events: Iterable[str | int], validate: bool):
    """An input_t without seq. Values: throttle, brake, handbrake [0, 1], steer [-1, 1]."""
    msg = m.input_t()
    msg.client_id = client_id
    mask = 0
    for name, value, bit, lo in (("throttle", throttle, m.input_t.THROTTLE, 0.0),
                                 ("brake", brake, m.input_t.BRAKE, 0.0),
                                 ("steer", steer, m.input_t.STEER, -1.0),
                                 ("handbrake", handbrake, m.input_t.HANDBRAKE, 0.0)):
        if value is None:
            continue
        if validate:
            check_range(name, value, lo, 1.0)
        setattr(msg, name, float(value))
        mask |= bit
    codes = []
    for e in events:
        if isinstance(e, str):
            code = EVENTS.get(e.lower().replace("-", "_"))
            if code is None:
                raise ValueError(f"event = {e!r} is not one of {', '.join(EVENTS)}")
        else:
            code = int(e)
            if validate:
                check_range("event", code, 1, len(EVENTS))
        codes.append(code)
    if len(codes) > MAX_EVENTS_PER_INPUT:
        raise ValueError(f"events: {len(codes)} given, allowed [0, {MAX_EVENTS_PER_INPUT}]")
    if mask == 0 and not codes:
        raise ValueError("nothing to send: give throttle, brake, steer, handbrake or events")
    msg.value_mask = mask
    msg.event_count = len(codes)
    msg.events = codes
    return msg


def build_frame_request(client_id: str, width: int, height: int, camera: str, orbit_angle_rad: float,
                        eye_m: Sequence[float], target_m: Sequence[float], hud: bool, legend: bool,
                        distance_m: float, height_m: float, format: str):
    """A frame_request_t without request id (ranges of msgs/frame_request_t.lcm)."""
    if camera not in CAMERAS:
        raise ValueError(f"camera = {camera!r} is not one of chase, orbit, top, free")
    if format not in FORMATS:
        raise ValueError(f"format = {format!r} is not one of png, rgba")
    width = check_int("width", width, *FRAME_WIDTH_RANGE)
    height = check_int("height", height, *FRAME_HEIGHT_RANGE)
    if not math.isfinite(orbit_angle_rad):
        raise ValueError(f"orbit_angle_rad = {orbit_angle_rad!r} is not finite")
    eye = [float(v) for v in eye_m]
    target = [float(v) for v in target_m]
    for name, vec in (("eye_m", eye), ("target_m", target)):
        if len(vec) != 3 or not all(math.isfinite(v) for v in vec):
            raise ValueError(f"{name} = {list(vec)!r} is not three finite numbers (x, y, z in m)")
    if camera == "free" and eye == target:
        raise ValueError(f"target_m = {target!r} must differ from eye_m")
    if distance_m != 0:
        check_range("distance_m", distance_m, 1, 500, " m (or 0 = the camera's default)")
    if height_m != 0:
        check_range("height_m", height_m, 0.1, 200, " m (or 0 = the camera's default)")
    req = m.frame_request_t()
    req.client_id = client_id
    req.width, req.height = width, height
    req.camera = CAMERAS[camera]
    req.format = FORMATS[format]
    req.orbit_angle_rad = float(orbit_angle_rad)
    req.eye_m, req.target_m = eye, target
    req.hud, req.legend = bool(hud), bool(legend)
    req.camera_distance_m, req.camera_height_m = float(distance_m), float(height_m)
    return req


def decode_frame_image(f) -> tuple[np.ndarray, bytes | None]:
    """(image (height, width, 3) uint8, PNG bytes or None) of a frame_t whose CRC was checked."""
    data = bytes(f.data)
    if f.format == m.frame_request_t.FORMAT_PNG:
        from PIL import Image  # Pillow only when a PNG frame is fetched

        with Image.open(io.BytesIO(data)) as img:
            img.load()
            if img.size != (f.width, f.height):
                raise TunesimError(f"frame: PNG is {img.size[0]}x{img.size[1]}, the frame says {f.width}x{f.height}")
            return np.asarray(img.convert("RGB"), dtype=np.uint8).copy(), data
    if len(data) != f.width * f.height * 4:
        raise TunesimError(f"frame: raw RGBA of {len(data)} bytes is not {f.width}x{f.height}x4")
    return np.frombuffer(data, dtype=np.uint8).reshape(f.height, f.width, 4)[:, :, :3].copy(), None


def _format_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _flatten(values: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out = []
    for k, v in values.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.extend(_flatten(v, key + "."))
        else:
            out.append((key, v))
    return out


def tuning_values_text(values: Mapping[str, Any]) -> str:
    """SET_TUNING_VALUES text: one key=value per line, nested mappings joined with '.'."""
    pairs = _flatten(values)
    if not pairs:
        raise ValueError("values: expected at least one key=value pair")
    lines = []
    for key, v in pairs:
        if not key or any(ch.isspace() for ch in key) or "=" in key or ";" in key:
            raise ValueError(f"values: key {key!r} is not a designer key (section.name)")
        text = _format_value(v)
        if not text or any(ch.isspace() for ch in text) or ";" in text:
            raise ValueError(f"values: {key} = {v!r} is not a single value")
        lines.append(f"{key}={text}")
    return "\n".join(lines)
