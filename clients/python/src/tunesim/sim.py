"""tunesim.Sim: the C++ simulation in-process, one car on one track, stepped on the caller's
thread with the GIL released. Inputs, events and retunes take effect at the next tick, as the
daemon applies them; state comes back as one NumPy record per call (no per-field objects)."""

from __future__ import annotations

import json
import os
from typing import Any, Optional

import numpy as np

from . import _core
from ._tuning import TuningLike, resolve_track, split_tuning

Snapshot = _core.Snapshot

# One float64 slot per scalar (bools 0 / 1, counters exact below 2**53); wheels are rows
# 0 front-left, 1 front-right, 2 rear-left, 3 rear-right.
STATE_DTYPE = np.dtype([(name, np.float64, tuple(shape)) for name, shape in _core.SimCore.state_layout()])


class Sim:
    """One car on one track.

    ``track``: a shipped track name ("gym", "flat", "bump") or a path to a track TOML file.
    ``tuning``: None (defaults), a tuning file path or shipped name ("soft"), a dict
    (``{"suspension": {"damping_factor": 0.7}}`` or ``{"suspension.damping_factor": 0.7}``), or
    ``"key=value"`` strings. Designer keys given as keyword arguments are applied last
    (``suspension__damping_factor=0.7``, or ``**{"suspension.damping_factor": 0.7}``).
    Errors raise ValueError with the daemon's text (key, value, allowed range).
    """

    def __init__(self, track: str | os.PathLike[str] = "gym", tuning: TuningLike = None, *, dt_s: float = 0.001,
                 force: bool = False, **designer: Any) -> None:
        file, assignments = split_tuning(tuning, designer)
        self._dt_s = float(dt_s)
        self._force = bool(force)
        self._core = _core.SimCore(resolve_track(track), file, assignments, self._dt_s, self._force)

    # ------------------------------------------------------------------ stepping and inputs
    def step(self, ticks: int = 1) -> None:
        """Simulates ticks ticks (the GIL is released meanwhile)."""
        if ticks < 0:
            raise ValueError(f"ticks = {ticks} is not allowed: must be >= 0")
        self._core.step(int(ticks))

    def set_input(self, throttle: Optional[float] = None, brake: Optional[float] = None,
                  steer: Optional[float] = None, handbrake: Optional[float] = None) -> None:
        """Held from the next tick on; a value left out keeps its current one. Ranges as INPUT:
        throttle, brake, handbrake [0, 1], steer [-1, 1] (positive steers left)."""
        if throttle is None or brake is None or steer is None or handbrake is None:
            held = self._core.held_inputs()
            throttle = held[0] if throttle is None else throttle
            brake = held[1] if brake is None else brake
            steer = held[2] if steer is None else steer
            handbrake = held[3] if handbrake is None else handbrake
        self._core.set_input(float(throttle), float(brake), float(steer), float(handbrake))

    @property
    def inputs(self) -> dict[str, float]:
        """The input values the next tick will apply."""
        return dict(zip(("throttle", "brake", "steer", "handbrake"), self._core.held_inputs()))

    def path_follower_inputs(self) -> tuple[float, float, float, float]:
        """(throttle, brake, steer, handbrake) that the closed-loop path follower (as the scripted
        lap and tunesim-bench drive) would apply now: ``sim.set_input(*sim.path_follower_inputs())``.
        Its lap progress lives outside the world: snapshots and restore do not include it."""
        return self._core.path_follower_inputs()

    @property
    def lap_completed(self) -> bool:
        """The path follower has driven a whole lap."""
        return self._core.lap_completed

    def send_event(self, event: str) -> None:
        """Applied once on the next tick: reset_car (also neutral inputs), shift_up, shift_down,
        toggle_auto_gearbox."""
        self._core.queue_event(event)

    def reset(self) -> None:
        """The car back to the track's start pose at rest, on the next tick."""
        self._core.queue_event("reset_car")

    def retune(self, tuning: TuningLike = None, *, force: Optional[bool] = None, **designer: Any) -> None:
        """A new tuning in force from the next tick, validated and solved like SET_TUNING."""
        file, assignments = split_tuning(tuning, designer)
        self._core.retune(file, assignments, self._dt_s, self._force if force is None else bool(force))

    # ------------------------------------------------------------------ state
    @property
    def tick(self) -> int:
        return self._core.tick

    @property
    def time_s(self) -> float:
        return self._core.tick * self._core.tick_dt_s

    @property
    def tick_dt_s(self) -> float:
        return self._core.tick_dt_s

    def state(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """The state as one record of STATE_DTYPE (fields: ``state()["position_m"]``,
        ``state()["normal_force_n"][2]`` ...). Pass ``out`` (``np.empty((), STATE_DTYPE)``) to
        reuse a buffer on a hot path."""
        if out is None:
            out = np.empty((), STATE_DTYPE)
        elif out.dtype != STATE_DTYPE or out.shape != ():
            raise ValueError("out must be np.empty((), tunesim.STATE_DTYPE)")
        self._core.write_state(out.reshape(1).view(np.float64))
        return out

    def state_vector(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """The same values as one flat float64 array (STATE_DTYPE order)."""
        if out is None:
            out = np.empty(STATE_DTYPE.itemsize // 8, np.float64)
        self._core.write_state(out)
        return out

    def events(self) -> list[tuple[str, int, float]]:
        """The events of the last tick: (kind, wheel or -1, value)."""
        return self._core.last_events()

    def state_message(self, *, paused: bool = False, run_mode: int = 0, speed_factor: float = 1.0,
                      replay_mode: int = 0, tuning_revision: int = 0) -> bytes:
        """The LCM-encoded state_t the daemon would publish for this world (its own fill_state),
        with the authentication fields zero. The keyword arguments are what the daemon takes from
        its loop and replay system rather than the world."""
        return self._core.state_message(paused, run_mode, speed_factor, replay_mode, tuning_revision)

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> Snapshot:
        """Every world component (the replay module's processors), with CRC-32s as the daemon records."""
        return self._core.snapshot()

    def restore(self, snapshot: Snapshot) -> None:
        """The world as it was at the snapshot; held inputs become the snapshot's last applied ones
        and pending events are dropped. The designer tuning reported stays the last one set."""
        self._core.restore(snapshot)

    def crc(self) -> int:
        """The snapshot CRC of the current world (CRC-32 of the component CRCs)."""
        return self._core.snapshot().crc

    def component_crcs(self) -> dict[str, int]:
        snap = self._core.snapshot()
        return dict(zip(self._core.component_names(), snap.component_crcs))

    # ------------------------------------------------------------------ tuning report
    def tuning_report(self) -> dict[str, Any]:
        """The solver's whole report: designer, derived, damper_clamps, stability, binding_limits, physics."""
        return json.loads(self._core.tuning_report())

    def derived(self) -> dict[str, Any]:
        """The tuning solver's derived quantities (rest length, elasticity, dampers ...)."""
        return self.tuning_report()["derived"]

    def stability(self) -> dict[str, Any]:
        """The RK4 stability report of the tuning (regimes, modes, margins, ride frequency)."""
        return self.tuning_report()["stability"]

    def tuning_toml(self) -> str:
        """The designer tuning as TOML (what tunesim-tune and the daemon read)."""
        return self._core.tuning_toml()
