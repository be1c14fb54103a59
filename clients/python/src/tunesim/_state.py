"""STATE (state_t) as NumPy arrays, and other decoded messages as plain dicts.

Built from the generated type's fields, so a field added to msgs/state_t.lcm appears here
without a code change: fixed-size numeric arrays become 1-D arrays, the four wheels become one
array per wheel field (shape (4,) or (4, 3), order front-left, front-right, rear-left,
rear-right), scalars stay Python numbers. Arrays are read-only (copy to change them). The
authentication trailer is left out.
"""

from __future__ import annotations

from typing import Any

import numpy as np

_AUTH_FIELDS = ("auth_counter", "auth_tag")


def _frozen(a: np.ndarray) -> np.ndarray:
    # One State is shared by latest_state() and every callback: nobody may change it for the others.
    a.flags.writeable = False
    return a


def _array(values) -> np.ndarray:
    if values and isinstance(values[0], bool):
        return _frozen(np.array(values, dtype=np.bool_))
    if values and all(isinstance(v, int) for v in values):
        return _frozen(np.array(values, dtype=np.int64))
    return _frozen(np.array(values, dtype=np.float64))


def _value(v) -> Any:
    if isinstance(v, (list, tuple)):
        if v and hasattr(v[0], "__slots__"):
            return [message_to_dict(x) for x in v]
        if v and isinstance(v[0], str):
            return list(v)
        return _array(v)
    if hasattr(v, "__slots__"):
        return message_to_dict(v)
    return v


def message_to_dict(msg) -> dict:
    """Every field of a decoded lcm-gen message but the auth trailer; arrays as NumPy."""
    return {name: _value(getattr(msg, name)) for name in msg.__slots__ if name not in _AUTH_FIELDS}


class Wheels:
    """Per-wheel fields of a STATE, each an array over the four wheels (FL, FR, RL, RR)."""

    suspension_length_m: np.ndarray          # (4,) m, mount -> wheel centre
    suspension_compression: np.ndarray       # (4,) 0 fully extended .. 1 at the bump stop
    suspension_velocity_m_per_s: np.ndarray  # (4,) m/s, positive = extending
    in_contact: np.ndarray                   # (4,) bool
    airborne: np.ndarray                     # (4,) bool
    sliding: np.ndarray                      # (4,) bool
    contact_point_m: np.ndarray              # (4, 3) m, world frame
    contact_normal: np.ndarray               # (4, 3) unit vectors
    penetration_m: np.ndarray                # (4,) m
    normal_force_n: np.ndarray               # (4,) N
    slip_ratio: np.ndarray                   # (4,)
    slip_angle_rad: np.ndarray               # (4,) rad
    spin_rad_per_s: np.ndarray               # (4,) rad/s
    steer_angle_rad: np.ndarray              # (4,) rad

    def __init__(self, wheels) -> None:
        names = [n for n in wheels[0].__slots__ if n not in _AUTH_FIELDS] if wheels else []
        for name in names:
            column = [getattr(w, name) for w in wheels]
            if isinstance(column[0], (list, tuple)):
                self.__dict__[name] = _frozen(np.array(column, dtype=np.float64))
            else:
                self.__dict__[name] = _array(column)
        self._names = tuple(names)

    def to_dict(self) -> dict:
        return {n: self.__dict__[n] for n in self._names}

    def __repr__(self) -> str:
        return f"Wheels(compression={self.suspension_compression!r})"


class State:
    """One STATE message (msgs/state_t.lcm): the simulation after a tick.

    Attributes mirror state_t's fields with their units in the names (see msgs/README.md):
    ``tick``, ``sim_time_s``, ``paused``, ``position_m`` (3,), ``orientation_wxyz`` (4,),
    ``velocity_m_per_s`` (3,), ``angular_velocity_rad_per_s`` (3,), ``speed_m_per_s``,
    ``wheels`` (:class:`Wheels`), ``gear``, ``engine_rpm``, ``throttle`` ... ``steer``,
    ``clamp_names`` (list) with ``clamp_ticks`` / ``clamp_requested_n_s_per_m`` /
    ``clamp_allowed_n_s_per_m`` arrays, and the counters. ``raw`` is the decoded state_t.
    """

    tick: int
    sim_time_s: float
    tick_dt_s: float
    paused: bool
    run_mode: int
    speed_factor: float
    replay_mode: int
    tuning_revision: int
    position_m: np.ndarray
    orientation_wxyz: np.ndarray
    velocity_m_per_s: np.ndarray
    angular_velocity_rad_per_s: np.ndarray
    yaw_rad: float
    forward_speed_m_per_s: float
    speed_m_per_s: float
    wheels: Wheels
    gear: int
    target_gear: int
    engine_rpm: float
    auto_gearbox: bool
    throttle: float
    brake: float
    steer: float
    handbrake: float

    def __init__(self, msg) -> None:
        names = []
        for name in msg.__slots__:
            if name in _AUTH_FIELDS:
                continue
            v = getattr(msg, name)
            if name == "wheels":
                self.__dict__[name] = Wheels(v)
            elif isinstance(v, (list, tuple)) and (not v or not isinstance(v[0], str)):
                self.__dict__[name] = _array(v)
            elif isinstance(v, (list, tuple)):
                self.__dict__[name] = list(v)
            else:
                self.__dict__[name] = v
            names.append(name)
        self._names = tuple(names)
        self.raw = msg

    def to_dict(self) -> dict:
        """Every field; ``wheels`` as a dict of arrays."""
        out = {n: self.__dict__[n] for n in self._names}
        out["wheels"] = self.wheels.to_dict()
        return out

    def __repr__(self) -> str:
        return (f"State(tick={self.tick}, paused={self.paused}, position_m={self.position_m!r}, "
                f"speed_m_per_s={self.speed_m_per_s:.3f})")
