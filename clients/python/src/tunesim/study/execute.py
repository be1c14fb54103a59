"""Dask execution of trial groups: an embedded LocalCluster (one single-threaded worker process
per core) or an existing scheduler (`--scheduler tcp://HOST:PORT`, workers started with
`dask worker` elsewhere). A group whose worker died is submitted once more, one trial per task,
so that a second death takes only the trial that caused it; a second death, or any other
exception in the task, comes back as the failure's reason. Results arrive in completion order;
the driver puts them back in trial order.

Dask's background work costs CPU in the driver (the embedded scheduler and the client share its
event loop) and in every worker, for the whole run whether tasks run or not. Measured on the
2-core machine with two idle workers (load average 25): 20 ms per second in the driver and 32 ms
in the workers with Dask's defaults, 7 and 8 with QUIET below; against two busy workers' 2000 ms
of evaluation per second that is 2.6 % against 0.8 % overhead, several times more when a loaded
machine stretches the run's wall time. What QUIET turns off serves
interactive use (the statistical profiler sampling every 10 ms, event-loop health ticks every
20 ms, the system monitor, work stealing and the memory manager, which have nothing to do with
one-task-per-worker trials and no data held between tasks)."""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator
from typing import Any, Optional

from .errors import StudyError
from .trial import run_trials

CONNECT_TIMEOUT_S = 10

QUIET = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
         "distributed.admin.system-monitor.interval": "5s", "distributed.admin.system-monitor.disk": False,
         "distributed.scheduler.work-stealing": False, "distributed.worker.memory.monitor-interval": "1s",
         "distributed.scheduler.active-memory-manager.start": False}


class Executor:
    def __init__(self, scheduler: Optional[str] = None, workers: Optional[int] = None):
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self._cluster: Any = None
        self.client: Any = None

    def __enter__(self) -> "Executor":
        import dask
        from distributed import Client, LocalCluster

        # A task whose worker dies is not rescheduled by the scheduler: the driver resubmits it
        # once itself, so "retried once" holds on an embedded cluster and a remote one alike.
        # worker-saturation 1.0: a single-threaded worker holds one task at a time, so a death takes
        # only the trials of that task.
        # QUIET applies to the embedded cluster's scheduler and workers (a LocalCluster's nannies
        # hand the driver's config to their workers) and to the client's side of a remote one.
        dask.config.set({"distributed.scheduler.allowed-failures": 0,
                         "distributed.scheduler.worker-saturation": 1.0, **QUIET})
        if self.scheduler:
            if not self.scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
                raise StudyError(f"--scheduler {self.scheduler!r} is not allowed: must be an address such as tcp://HOST:8786")
            try:
                self.client = Client(self.scheduler, timeout=CONNECT_TIMEOUT_S)
            except (OSError, TimeoutError) as e:
                raise StudyError(f"--scheduler {self.scheduler}: cannot reach the Dask scheduler within "
                                 f"{CONNECT_TIMEOUT_S} s ({e}); is `dask scheduler` running there?") from None
            self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))
        else:
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self._cluster)
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.client is not None:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def worker_count(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def run(self, manoeuvres: list[str], baseline: Optional[str], groups: list[list[tuple[int, dict[str, float]]]],
            on_result: Callable[[dict[str, Any]], None] | None = None) -> Iterator[dict[str, Any]]:
        """Yields one result per trial of every group (trial.run_trials's dicts), a failed group as
        {"number", "error", "worker"} per trial. Each group is one Dask task (its retry, one task
        per trial)."""
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        attempts: dict[Any, tuple[int, list[tuple[int, dict[str, float]]]]] = {}
        futures = []
        for group in groups:
            f = self.client.submit(run_trials, manoeuvres, baseline, group, pure=False)
            attempts[f.key] = (1, group)
            futures.append(f)
        pending = as_completed(futures)
        for f in pending:
            attempt, group = attempts.pop(f.key)
            try:
                results = f.result()
            except KilledWorker as e:
                if attempt < 2:
                    for single in ([trial] for trial in group):
                        again = self.client.submit(run_trials, manoeuvres, baseline, single, pure=False)
                        attempts[again.key] = (attempt + 1, single)
                        pending.add(again)
                    continue
                results = [{"number": n, "params": p, "error": f"the worker died twice running it ({e})",
                            "worker": "", "metrics": {}, "seconds": 0.0, "simulated_s": 0.0} for n, p in group]
            except Exception as e:  # anything else the task raised: the trial fails with it
                results = [{"number": n, "error": f"{type(e).__name__}: {e}", "worker": "", "metrics": {},
                            "seconds": 0.0, "simulated_s": 0.0} for n, _ in group]
            for r in results:
                r["attempts"] = attempt
                yield r
