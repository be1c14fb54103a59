"""Optuna driving: ask K trials, run them on Dask, tell the K in trial order.

Determinism: the sampler is re-created for every batch with a seed derived from the study's seed
and the number of trials already in the storage, and tells happen in trial-number order after the
whole batch is back, so what the sampler sees never depends on the number of workers or the order
in which they finish. Storage is Optuna's journal file in the output folder (storage.py;
`optuna-dashboard OUT/study.journal` opens it). Each result is written to its trial (user
attribute "result") the moment it arrives, so a driver killed with -9 loses only trials still
running on workers:
a resumed study tells the trials whose results were kept, and runs the others again (the
interrupted trial is marked failed, "interrupted", and its parameters are enqueued)."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, Optional

from .errors import StudyError
from .spec import Study

INTERRUPTED = "interrupted"


def storage_path(out: Path) -> Path:
    from .storage import location

    return location(out)


def fingerprint(spec: Study) -> str:
    """What a resumed study must share with the stored one (not trials, batch or seed)."""
    text = json.dumps({"manoeuvres": spec.manoeuvres, "baseline": spec.baseline, "sampler": spec.sampler,
                       "dimensions": [d.__dict__ for d in spec.dimensions],
                       "objectives": [(o.expr.text, o.direction) for o in spec.objectives],
                       "constraints": [c.text for c in spec.constraints]}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def make_sampler(spec: Study, seed: int) -> Any:
    import optuna

    if spec.sampler == "tpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True,
                                          n_startup_trials=min(10, max(1, spec.trials // 4)))
    if spec.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed,
                                             population_size=max(4, min(50, spec.batch * 2)))
    if spec.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed)
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.GridSampler({d.key: d.grid() for d in spec.dimensions}, seed=seed)


def distributions(spec: Study) -> dict[str, Any]:
    import optuna

    return {d.key: optuna.distributions.FloatDistribution(d.low, d.high, log=d.log, step=d.step)
            for d in spec.dimensions}


def open_study(spec: Study, out: Path) -> Any:
    import optuna

    from .storage import open_storage

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    out.mkdir(parents=True, exist_ok=True)
    study = optuna.create_study(study_name=spec.name, storage=open_storage(out), load_if_exists=True,
                                directions=[o.direction for o in spec.objectives],
                                sampler=make_sampler(spec, spec.seed))
    stored = study.user_attrs.get("fingerprint")
    if stored is None:
        study.set_user_attr("fingerprint", fingerprint(spec))
        study.set_user_attr("objectives", [o.expr.text for o in spec.objectives])
        study.set_user_attr("constraints", [c.text for c in spec.constraints])
        study.set_user_attr("seed", spec.seed)
    elif stored != fingerprint(spec):
        raise StudyError(f"{out}: holds study '{spec.name}' with another search space, objectives or sampler; "
                         "resume it with the same study file or choose another --out")
    elif study.user_attrs.get("seed") != spec.seed:
        raise StudyError(f"{out}: holds study '{spec.name}' run with seed = {study.user_attrs.get('seed')}, "
                         f"not {spec.seed}; resume with the same seed or choose another --out")
    return study


def counted(trial: Any) -> bool:
    """A trial that counts toward the study's number: complete, or failed by its evaluation."""
    import optuna

    if trial.state == optuna.trial.TrialState.COMPLETE:
        return True
    return trial.state == optuna.trial.TrialState.FAIL and trial.user_attrs.get("fail_reason") != INTERRUPTED


def _set(study: Any, number: int, key: str, value: Any) -> None:
    """A user attribute straight into the storage (a Trial object would call the sampler)."""
    trial_id = study._storage.get_trial_id_from_study_id_trial_number(study._study_id, number)
    study._storage.set_trial_user_attr(trial_id, key, value)


def tell(study: Any, spec: Study, number: int, result: dict[str, Any]) -> None:
    """Tells Optuna a result (already stored on the trial as "result"): values, or FAIL with the
    reason. Few storage writes: each is a journal append (with SQLite, a commit)."""
    import optuna

    metrics = result.get("metrics", {})
    reason = result.get("error")
    values = [o.expr.value(metrics) for o in spec.objectives]
    if reason is None:
        bad = [o.expr.text for o, v in zip(spec.objectives, values) if not math.isfinite(v)]
        if bad:
            reason = f"objective {', '.join(bad)} is undefined (NaN) for these parameters"
    if reason is not None:
        _set(study, number, "fail_reason", reason)
        study.tell(number, state=optuna.trial.TrialState.FAIL)
        return
    if spec.constraints:
        # Optuna's record of constraints (the list form Trial.constraints reads): TPE and NSGA-II
        # prefer feasible trials, optuna-dashboard shows them.
        trial_id = study._storage.get_trial_id_from_study_id_trial_number(study._study_id, number)
        study._storage.set_trial_system_attr(trial_id, "constraints", [c.violation(metrics) for c in spec.constraints])
    study.tell(number, values)


def recover(study: Any, spec: Study) -> int:
    """Trials a killed driver left RUNNING: tells those whose result was kept, marks the others
    failed ("interrupted") and enqueues their parameters. Returns how many were told."""
    import optuna

    told = 0
    running = sorted(study.get_trials(deepcopy=False, states=[optuna.trial.TrialState.RUNNING]), key=lambda t: t.number)
    for t in running:
        if "result" in t.user_attrs:
            tell(study, spec, t.number, t.user_attrs["result"])
            told += 1
        else:
            _set(study, t.number, "fail_reason", INTERRUPTED)
            study.tell(t.number, state=optuna.trial.TrialState.FAIL)
            if len(t.params) == len(spec.dimensions):  # else killed while asking: nothing ran
                study.enqueue_trial(dict(t.params), skip_if_exists=False)
    return told


def batch_seed(seed: int, trials_in_storage: int) -> int:
    return (seed * 1_000_003 + trials_in_storage) % (2**32)


def group_size(per_task: Optional[int], batch_size: int, workers: int) -> int:
    """Trials per Dask task: as given, else the batch spread evenly over the workers (one task per
    worker and batch: Dask's cost per task, a few ms of CPU in the driver and the worker, is paid
    once per worker instead of once per trial). The grouping never changes a result."""
    if per_task is not None:
        return per_task
    return max(1, math.ceil(batch_size / max(1, workers)))


def run(spec: Study, out: Path, executor: Any, *, per_task: Optional[int] = None,
        progress: Optional[Callable[[Any, dict[str, Any]], None]] = None) -> Any:
    """Runs the study to spec.trials counted trials (resuming what the storage holds)."""
    from .storage import sync

    study = open_study(spec, out)
    recover(study, spec)
    dists = distributions(spec)
    while True:
        trials = study.get_trials(deepcopy=False)
        remaining = spec.trials - sum(1 for t in trials if counted(t))
        if remaining <= 0:
            break
        study.sampler = make_sampler(spec, batch_seed(spec.seed, len(trials)))
        asked = [study.ask(dists) for _ in range(min(spec.batch, remaining))]
        jobs = [(t.number, dict(t.params)) for t in asked]
        size = group_size(per_task, len(jobs), executor.workers)
        groups = [jobs[i:i + size] for i in range(0, len(jobs), size)]
        results: dict[int, dict[str, Any]] = {}
        for r in executor.run(spec.manoeuvres, spec.baseline, groups):
            _set(study, r["number"], "result", r)  # kept if the driver dies now
            results[r["number"]] = r
            if progress:
                progress(study, r)
        for number in sorted(results):
            tell(study, spec, number, results[number])
        sync(out)
    return study
