"""The terminal progress line: trials done, best so far, rate and ETA. On a terminal it rewrites
one line; otherwise it prints a line every `every` trials and the last one. Wall-clock time is
used only here, never for what the study computes."""

from __future__ import annotations

import math
import sys
import time
from typing import Any, Optional, TextIO

from .spec import Study


class Progress:
    def __init__(self, spec: Study, done_before: int, stream: TextIO = sys.stderr, every: int = 10):
        self.spec = spec
        self.done = done_before
        self.started = done_before
        self.stream = stream
        self.tty = stream.isatty()
        self.every = every
        self.t0 = time.monotonic()
        self.best: Optional[tuple[float, int]] = None
        self.failed = 0

    def _feasible(self, metrics: dict[str, float]) -> bool:
        return all(c.violation(metrics) <= 0 for c in self.spec.constraints)

    def __call__(self, study: Any, result: dict[str, Any]) -> None:
        self.done += 1
        objective = self.spec.objectives[0]
        metrics = result.get("metrics", {})
        if result.get("error"):
            self.failed += 1
        elif self._feasible(metrics):
            v = objective.expr.value(metrics)
            better = self.best is None or (v < self.best[0] if objective.direction == "minimize" else v > self.best[0])
            if math.isfinite(v) and better:
                self.best = (v, result["number"])
        if self.tty or self.done % self.every == 0 or self.done >= self.spec.trials:
            self.stream.write(("\r" if self.tty else "") + self.line() + ("" if self.tty else "\n"))
            self.stream.flush()

    def line(self) -> str:
        elapsed = time.monotonic() - self.t0
        ran = self.done - self.started
        rate = ran / elapsed if elapsed > 0 else 0.0
        eta = (self.spec.trials - self.done) / rate if rate > 0 else math.inf
        best = "none feasible yet" if self.best is None else \
            f"{self.spec.objectives[0].expr.text} = {self.best[0]:.6g} (trial {self.best[1]})"
        failed = f", {self.failed} failed" if self.failed else ""
        eta_text = f"{eta:.0f} s" if math.isfinite(eta) else "?"
        return f"trials {self.done}/{self.spec.trials}{failed} | best {best} | {rate:.2f} trials/s | ETA {eta_text}"

    def finish(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
