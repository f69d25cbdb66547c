"""Sweeps: run every trial of an experiment file, on Ray or in this process, resumably.

``run_sweep(experiment)`` trains the experiment's trials (pretraining first; a ``*-pre`` trial
receives its LTL module through a Ray task dependency), evaluates them, and copies each trial's
small results (``log.csv``, ``config.json``, ``eval-*.json``, ``trial.json``) to
``results/<experiment>/<trial>/``; checkpoints and models stay in ``runs/<experiment>/<trial>/``.
A trial whose results are recorded is skipped, an interrupted one resumes from its checkpoint,
and a failing one is reported without stopping the others. ``sweep_status`` lists every
trial's state. docs/sweeps.md explains the choices (Ray core tasks rather than Tune).
"""

from __future__ import annotations

import datetime
import fcntl
import fnmatch
import json
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import torch

from ..atomic_write import atomic_output
from ..errors import UserError
from ..shipped import module_of_run
from .adopt import (
    RECORD_FILE,
    adopt_results,
    adopt_runs,
    adopted_from,
    checkpointed_frames,
    finished_frames,
)
from .events import Board, Event, EventOrder
from .files import Experiment, Trial, expand, suite_file
from .portable import committed_text

THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
MODULE_FILE = "ltl_module.pt"
PRETRAINED_FILE = "pretrained_ltl_module.pt"   # a *-pre trial's copy of its pretraining's module
ERROR_FILE = "error.txt"


class SweepLocked(UserError):
    """Another sweep holds this experiment's lock."""


@dataclass
class TrialResult:
    """What a trial sends back: its small result files, the LTL module of a pretraining, or
    the error that stopped it."""

    name: str
    ok: bool
    frames: int = 0
    resumed_from: int = 0
    trained: bool = False
    seconds: float = 0.0
    files: dict[str, str] = field(default_factory=dict)
    module: bytes | None = None
    error: str | None = None
    threads: int = 0          # torch's intra-op threads while the trial ran


@dataclass(frozen=True)
class SweepPaths:
    """Where an experiment's runs (ignored) and results (committed) live."""

    runs: Path
    results: Path

    @classmethod
    def of(cls, experiment: Experiment, root: str | Path = ".") -> SweepPaths:
        root = Path(root)
        return cls(root / "runs" / experiment.name, root / "results" / experiment.name)

    @property
    def root(self) -> Path:
        """The folder holding ``runs/`` and ``results/``."""
        return self.results.parent.parent

    def run_dir(self, trial: Trial) -> Path:
        return self.runs / trial.name

    def result_dir(self, trial: Trial) -> Path:
        return self.results / trial.name


# --------------------------------------------------------------------------- one trial (worker)


def cap_threads(threads: int) -> None:
    """One trial, ``threads`` cores: torch's intra-op pool, and the OpenMP/BLAS variables for
    anything the trial starts (RayExecutor sets them for the workers themselves)."""
    for name in THREAD_VARIABLES:
        os.environ[name] = str(threads)
    torch.set_num_threads(threads)


def execute_trial(trial: Trial, run_dir: str, pretrained: TrialResult | bytes | None,
                  board: Any) -> TrialResult:
    """Train (or resume) and evaluate one trial in ``run_dir``; never raises: an error comes
    back as a failed :class:`TrialResult` with its traceback."""
    start = time.perf_counter()
    try:
        cap_threads(int(trial.train.get("threads", 1)))
        out = Path(run_dir)
        out.mkdir(parents=True, exist_ok=True)
        module = _place_module(trial, out, pretrained)
        config = trial.config(out, module)
        resumed, trained = _train(trial, config, out, board)
        files = _evaluate(trial, out)
        for name in ("log.csv", "config.json"):
            files[name] = (out / name).read_text()
        blob = (out / MODULE_FILE).read_bytes() if trial.is_pretraining else None
        result = TrialResult(trial.name, True, finished_frames(out) or 0, resumed, trained,
                             time.perf_counter() - start, files, blob,
                             threads=torch.get_num_threads())
    except Exception:  # noqa: BLE001 - any failure is reported, the sweep goes on
        result = TrialResult(trial.name, False, seconds=time.perf_counter() - start,
                             error=traceback.format_exc())
    board.post(Event.now("end", trial.name, result.frames))
    return result


def _place_module(trial: Trial, out: Path, pretrained: TrialResult | bytes | None) -> Path | None:
    """Write the pretraining's LTL module into the trial's folder (None: not a *-pre trial)."""
    if trial.pretrained_from is None:
        return None
    if isinstance(pretrained, TrialResult):
        if not pretrained.ok:
            raise RuntimeError(f"its pretraining {trial.pretrained_from} failed:\n"
                               f"{pretrained.error}")
        pretrained = pretrained.module
    if not pretrained:
        raise RuntimeError(f"no LTL module from its pretraining {trial.pretrained_from}")
    path = out / PRETRAINED_FILE
    if not path.is_file() or path.read_bytes() != pretrained:
        with atomic_output(path) as tmp:
            tmp.write_bytes(pretrained)
    return path


def _train(trial: Trial, config: Any, out: Path, board: Any) -> tuple[int, bool]:
    """Train unless a finished model is there; resume from the checkpoint if one is."""
    from ..training import pretrain, train
    if (finished_frames(out) or 0) >= trial.frames and (not trial.is_pretraining
                                               or (out / MODULE_FILE).is_file()):
        return 0, False
    resume = (out / "checkpoint.pt").is_file()
    resumed = checkpointed_frames(out)
    board.post(Event.now("start", trial.name, resumed))

    def report(row: dict[str, Any]) -> None:
        board.post(Event.now("frames", trial.name, int(row["frames"])))

    if trial.is_pretraining:
        pretrain(config, resume=resume, on_update=report)
    else:
        train(config, resume=resume, on_update=report)
    return resumed, True


def _evaluate(trial: Trial, out: Path) -> dict[str, str]:
    """Each (split, maps) and (suite, maps) evaluation of the trained model, as JSON text
    (cached in ``out``)."""
    if trial.evaluation is None:
        return {}
    from ..evaluation import evaluate
    from ..training import load_run
    spec, files, run = trial.evaluation, {}, None
    for split in spec.splits:
        for maps in spec.maps:
            name = f"eval-{split}-{maps}.json"
            if not _evaluated(out / name, spec):
                run = run or load_run(out)
                stats = evaluate(run, split, episodes=spec.episodes, seed=spec.seed,
                                 deterministic=spec.deterministic, maps=maps)
                record = {"tasks": split, "maps": maps, "seed": spec.seed,
                          "deterministic": spec.deterministic, **stats.summary()}
                _write_text(out / name, json.dumps(_finite(record), indent=2) + "\n")
            files[name] = (out / name).read_text()
    modes = [(False, spec)] + ([(True, replace(spec, deterministic=True))]
                               if spec.greedy_suites else [])
    for greedy, mode in modes:
        for suite, lines in spec.suites:
            for maps in spec.maps:
                name = suite_file(suite, maps, greedy)
                if not _evaluated(out / name, mode, lines):
                    run = run or load_run(out)
                    _write_text(out / name, _suite_record(run, suite, lines, maps, mode))
                files[name] = (out / name).read_text()
    return files


def _suite_record(run: Any, suite: str, lines: tuple[tuple[int, str], ...], maps: str,
                  spec: Any) -> str:
    """Each formula of a suite played ``spec.episodes`` times, as JSON text."""
    from ltlcore import parse
    from ltlcore.formula_file import FormulaLine

    from ..evaluation import evaluate_formulas
    parsed = [FormulaLine(line, text, parse(text)) for line, text in lines]
    results = evaluate_formulas(run, parsed, episodes=spec.episodes, seed=spec.seed,
                                deterministic=spec.deterministic, maps=maps)
    return suite_record(suite, results, maps, spec.episodes, spec.seed, spec.deterministic)


def suite_record(suite: str, results: Sequence[tuple[Any, Any]], maps: str, episodes: int,
                 seed: int, deterministic: bool) -> str:
    """The record (``suite-<name>-<maps>.json`` text) of one run's ``evaluate_formulas``
    results: what the sweep writes, and ``ltlrl evaluate --record``."""
    record = {"suite": suite, "maps": maps, "episodes": episodes, "seed": seed,
              "deterministic": deterministic,
              "formulas": [_finite({"line": line.line, "formula": line.text, **stats.summary()})
                           for line, stats in results]}
    return json.dumps(record, indent=2) + "\n"


def _evaluated(path: Path, spec: Any, lines: tuple[tuple[int, str], ...] | None = None) -> bool:
    """Whether ``path`` holds an evaluation made with these episodes, seed and policy mode
    (and, for a suite, these ``lines``)."""
    try:
        done = json.loads(path.read_text())
    except (OSError, ValueError):
        return False
    same = (done.get("episodes"), done.get("seed"), done.get("deterministic")) == \
        (spec.episodes, spec.seed, spec.deterministic)
    if lines is None:
        return same
    played = [(f.get("line"), f.get("formula")) for f in done.get("formulas", [])]
    return same and played == [tuple(line) for line in lines]


def _finite(record: dict[str, Any]) -> dict[str, Any]:
    """NaN (e.g. no successful episode) as JSON null."""
    return {k: None if isinstance(v, float) and v != v else v for k, v in record.items()}


def _write_text(path: Path, text: str) -> None:
    with atomic_output(path) as tmp:
        tmp.write_text(text)


# --------------------------------------------------------------------------- executors


class Executor(Protocol):
    """Runs :func:`execute_trial` calls; a handle stands for a call's future result."""

    hold: float   # seconds an event may lag one posted before it (see EventOrder)

    def subscribe(self, listener: Callable[[Event], None]) -> None: ...
    def submit(self, trial: Trial, run_dir: str, dependency: Any) -> Any: ...
    def put(self, value: bytes) -> Any: ...
    def wait(self, handles: list[Any], timeout: float) -> list[Any]: ...
    def result(self, handle: Any) -> TrialResult: ...
    def close(self) -> None: ...


class LocalExecutor:
    """Runs the trials one after another in this process (no Ray: debugging and tests)."""

    hold = 0.0    # events reach the listener as they are posted

    def __init__(self, trial_fn: Callable[..., TrialResult] = execute_trial) -> None:
        self._fn = trial_fn
        self._board = Board()
        self._queue: list[list[Any]] = []
        self._results: dict[int, TrialResult] = {}

    def subscribe(self, listener: Callable[[Event], None]) -> None:
        self._board = Board(listener)

    def submit(self, trial: Trial, run_dir: str, dependency: Any) -> int:
        self._queue.append([trial, run_dir, dependency])
        return len(self._queue) - 1

    def put(self, value: bytes) -> bytes:
        return value

    def wait(self, handles: list[int], timeout: float) -> list[int]:
        finished = [h for h in handles if h in self._results]
        if finished:
            return finished
        handle = min(handles)
        trial, run_dir, dependency = self._queue[handle]
        if isinstance(dependency, int):
            dependency = self._results[dependency]
        self._results[handle] = self._fn(trial, run_dir, dependency, self._board)
        return [handle]

    def result(self, handle: int) -> TrialResult:
        return self._results[handle]

    def close(self) -> None:
        pass


class _ActorBoard:
    """What a Ray task sees of the board: posting is one fire-and-forget actor call."""

    def __init__(self, actor: Any) -> None:
        self._actor = actor

    def post(self, event: Event) -> None:
        self._actor.post.remote(event)


class RayExecutor:
    """One Ray task per trial (``num_cpus`` = the trial's threads); a pretraining's result is
    passed to its dependants as an ObjectRef argument, so Ray starts them once it exists."""

    hold = 1.0    # events from different workers reach the board in about the order posted

    def __init__(self, address: str | None = None, num_cpus: int | None = None,
                 trial_fn: Callable[..., TrialResult] = execute_trial, **init: Any) -> None:
        self._options = dict(address=address, num_cpus=None if address else num_cpus, **init)
        self._fn = trial_fn
        self._ray: Any = None
        self._board: Any = None  # a Ray actor handle of a Board, once subscribed
        self._owner = False
        self._listener: Callable[[Event], None] = lambda event: None

    def subscribe(self, listener: Callable[[Event], None]) -> None:
        """Start (or join) Ray, then route the trials' events to ``listener``."""
        import ray
        self._ray, self._listener = ray, listener
        if not ray.is_initialized():
            env = {"env_vars": {name: "1" for name in THREAD_VARIABLES}}
            handler = signal.getsignal(signal.SIGTERM)
            ray.init(include_dashboard=False, runtime_env=env, **self._options)
            if callable(handler) and threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGTERM, handler)  # ray.init put a crash handler there
            self._owner = True
        self._task = ray.remote(max_retries=0)(self._fn)
        self._board = ray.remote(num_cpus=0)(Board).remote()

    def submit(self, trial: Trial, run_dir: str, dependency: Any) -> Any:
        cpus = int(trial.train.get("threads", 1))
        return self._task.options(num_cpus=cpus, name=trial.name).remote(
            trial, run_dir, dependency, _ActorBoard(self._board))

    def put(self, value: bytes) -> Any:
        return self._ray.put(value)

    def wait(self, handles: list[Any], timeout: float) -> list[Any]:
        ready, _ = self._ray.wait(handles, num_returns=len(handles), timeout=timeout)
        for event in self._ray.get(self._board.drain.remote()):
            self._listener(event)
        return ready

    def result(self, handle: Any) -> TrialResult:
        try:
            return self._ray.get(handle)
        except self._ray.exceptions.RayError as exc:  # worker died, dependency lost, ...
            return TrialResult("?", False, error=f"{type(exc).__name__}: {exc}")

    def close(self) -> None:
        if self._owner:
            self._ray.shutdown()
            self._owner = False


# --------------------------------------------------------------------------- state and records


@dataclass
class TrialState:
    """Where one trial stands, from what is on disk."""

    trial: Trial
    state: str            # done | partial | failed | pending
    frames: int = 0
    detail: str = ""
    fps: float = 0.0      # a partial trial's frames per second over its last logged updates

    def remaining(self) -> str:
        """About how long a partial trial needs to its frames at its recent speed ('' if
        unknown)."""
        if self.state != "partial" or self.fps <= 0 or self.frames >= self.trial.frames:
            return ""
        seconds = (self.trial.frames - self.frames) / self.fps
        span = f"about {seconds / 3600:.1f} h" if seconds >= 5400 else \
            f"about {seconds / 60:.0f} min" if seconds >= 60 else "under a minute"
        return f"{span} more at {self.fps:,.0f} frames/s"


def _record_matches(trial: Trial, record: Path) -> bool:
    """Whether ``trial.json`` describes this very trial (same frames, overrides, ...)."""
    try:
        saved = json.loads(record.read_text())["trial"]
    except (OSError, ValueError, KeyError):
        return False
    return saved == json.loads(json.dumps(trial.to_dict()))


def _recorded(trial: Trial, results: Path) -> bool:
    """Whether ``results`` holds this trial's record and every evaluation it asks for."""
    evals = trial.evaluation.files() if trial.evaluation else []
    return _record_matches(trial, results / RECORD_FILE) and \
        all((results / name).is_file() for name in evals)


def trial_state(trial: Trial, paths: SweepPaths) -> TrialState:
    """done: its results are recorded; failed: its last attempt raised; partial: a run was
    started (it resumes from its checkpoint); pending: nothing yet."""
    results, runs = paths.result_dir(trial), paths.run_dir(trial)
    if _recorded(trial, results):
        return TrialState(trial, "done", trial.frames)
    frames, fps = _log_tail(runs / "log.csv")
    if (runs / ERROR_FILE).is_file():
        lines = (runs / ERROR_FILE).read_text().strip().splitlines()
        return TrialState(trial, "failed", frames, lines[-1] if lines else "")
    if frames:
        return TrialState(trial, "partial", frames, fps=fps)
    if (results / RECORD_FILE).is_file():
        return TrialState(trial, "pending", detail="its recorded results are of other settings "
                          "or lack an evaluation, and its run is gone: it trains again")
    return TrialState(trial, "pending")


def _log_tail(log: Path, rows: int = 10) -> tuple[int, float]:
    """The frames of a log.csv's last row, and the median frames/s of its last ``rows`` rows
    ((0, 0.0) when there are none)."""
    if not log.is_file():
        return 0, 0.0
    lines = log.read_text().strip().splitlines()
    if len(lines) < 2:
        return 0, 0.0
    header = lines[0].split(",")
    try:
        frames = int(lines[-1].split(",")[header.index("frames")])
        column = header.index("fps")
        speeds = sorted(float(line.split(",")[column]) for line in lines[1:][-rows:])
    except (ValueError, IndexError):
        return 0, 0.0
    return frames, speeds[len(speeds) // 2]


def _record(trial: Trial, result: TrialResult, paths: SweepPaths) -> None:
    """Write a finished trial's results (atomically, ``trial.json`` last: it marks them done)."""
    folder = paths.result_dir(trial)
    for name, text in result.files.items():
        _write_text(folder / name, committed_text(name, text))
    runs = paths.run_dir(trial)
    if result.module is not None and not (runs / MODULE_FILE).is_file():
        with atomic_output(runs / MODULE_FILE) as tmp:   # the worker ran on another node
            tmp.write_bytes(result.module)
    (runs / ERROR_FILE).unlink(missing_ok=True)
    now = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    record = {"trial": trial.to_dict(), "frames": result.frames, "seconds": result.seconds,
              "resumed_from": result.resumed_from, "threads": result.threads,
              "adopted_from": adopted_from(runs, paths.root), "finished": now}
    earlier = None if result.trained else _training_record(folder / RECORD_FILE, result.frames)
    if earlier:
        record.update(earlier, evaluated=now)
    _write_text(folder / RECORD_FILE, json.dumps(record, indent=2) + "\n")


def _training_record(path: Path, frames: int) -> dict[str, Any] | None:
    """What an earlier ``trial.json`` says of the training (its time, threads, when it
    finished), where it recorded the same frames: a trial that is only evaluated again keeps
    it."""
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if old.get("frames") != frames:
        return None
    return {k: old[k] for k in ("seconds", "resumed_from", "threads", "finished") if k in old}


def _record_failure(trial: Trial, result: TrialResult, paths: SweepPaths) -> None:
    _write_text(paths.run_dir(trial) / ERROR_FILE, result.error or "unknown error")


@contextmanager
def sweep_lock(runs: Path) -> Iterator[None]:
    """Hold ``runs/<experiment>/.sweep.lock`` (the OS drops it if the sweep is killed)."""
    runs.mkdir(parents=True, exist_ok=True)
    with open(runs / ".sweep.lock", "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "?"
            raise SweepLocked(f"another sweep is running {runs.name} (pid {holder}); wait for it "
                              "or stop it first") from None
        handle.seek(0)
        handle.truncate()
        handle.write(str(os.getpid()))
        handle.flush()
        try:
            yield
        finally:
            handle.seek(0)
            handle.truncate()
            fcntl.flock(handle, fcntl.LOCK_UN)


def sweep_running(runs: Path) -> bool:
    """Whether a sweep holds the experiment's lock now."""
    lock = runs / ".sweep.lock"
    if not lock.is_file():
        return False
    with open(lock) as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(handle, fcntl.LOCK_UN)
    return False


# --------------------------------------------------------------------------- the driver


class Display:
    """One progress bar over all frames of the sweep, and a line per trial event."""

    def __init__(self, frames: dict[str, int], total: int, bar: bool,
                 write: Callable[[str], None] = print) -> None:
        self.frames = dict(frames)
        self._write = write
        self._bar = None
        if bar and sys.stderr.isatty():
            from tqdm import tqdm
            self._bar = tqdm(total=total, initial=sum(self.frames.values()), unit="frames",
                             unit_scale=True, dynamic_ncols=True, desc="sweep")

    def line(self, text: str) -> None:
        if self._bar is not None:
            self._bar.write(text)
        else:
            self._write(text)

    def set_frames(self, name: str, frames: int) -> None:
        self.frames[name] = frames
        if self._bar is not None:
            self._bar.n = sum(self.frames.values())
            self._bar.refresh()

    def event(self, event: Event) -> None:
        if event.kind == "start":
            how = f"resuming at {event.frames:,} frames" if event.frames else "from scratch"
            self.line(f"start  {event.name} ({how})")
        self.set_frames(event.name, event.frames)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


@dataclass
class SweepSummary:
    """What a sweep did: trials finished now, skipped as already done, and failed (with errors)."""

    finished: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)


def _plan(trials: list[Trial], states: dict[str, TrialState], paths: SweepPaths,
          ) -> tuple[list[Trial], dict[str, Path]]:
    """The trials to run, and the recorded pretrainings whose module a trial to run loads
    from disk. A recorded pretraining whose module is not on this machine (a fresh clone)
    takes the shipped module that the same run made, if one ships, else runs again."""
    todo = [t for t in trials if states[t.name].state != "done"]
    needed = {t.pretrained_from for t in todo if t.pretrained_from}
    modules = {}
    for trial in trials:
        if trial.name in needed and states[trial.name].state == "done":
            module = paths.run_dir(trial) / MODULE_FILE
            if not module.is_file():
                module = _shipped_module(paths.result_dir(trial)) or module
            if module.is_file():
                modules[trial.name] = module
            else:
                todo.append(trial)
    order = {t.name: i for i, t in enumerate(trials)}
    return sorted(todo, key=lambda t: order[t.name]), modules


def _shipped_module(results: Path) -> Path | None:
    """The shipped module that the recorded pretraining in ``results`` made, if one ships."""
    try:
        config = json.loads((results / "config.json").read_text())
    except (OSError, ValueError):
        return None
    return module_of_run(config)


def select(trials: list[Trial], only: Sequence[str]) -> list[Trial]:
    """The trials whose names match a pattern of ``only`` (shell-style, e.g. ``*-gru-s[12]``),
    with the pretrainings they load; all of them when ``only`` is empty."""
    if not only:
        return trials
    chosen = {t.name for t in trials if any(fnmatch.fnmatchcase(t.name, p) for p in only)}
    if not chosen:
        raise UserError(f"--only {' '.join(only)}: no trial matches; trials are named like "
                        f"{trials[-1].name!r} (see --status)")
    chosen |= {t.pretrained_from for t in trials if t.name in chosen and t.pretrained_from}
    return [t for t in trials if t.name in chosen]


def run_sweep(experiment: Experiment, executor: Executor | None = None, root: str | Path = ".",
              progress: bool = True, write: Callable[[str], None] = print,
              adopt: Sequence[str | Path] = (), only: Sequence[str] = ()) -> SweepSummary:
    """Run every trial of ``experiment`` that is not done yet (see the module docstring), or
    those that ``only`` selects (:func:`select`); pending trials first adopt matching finished
    runs from the ``adopt`` folders (``ltlrl.adopt``). ``experiment.json`` records the whole
    experiment either way."""
    every = expand(experiment)
    trials = select(every, only)
    paths = SweepPaths.of(experiment, root)
    summary = SweepSummary()
    with sweep_lock(paths.runs):
        _write_text(paths.results / "experiment.json",
                    json.dumps(experiment.to_dict(), indent=2) + "\n")
        states = {t.name: trial_state(t, paths) for t in trials}
        if adopt:
            sources = [Path(a) for a in adopt]
            # runs first: a pretraining's run brings the module that its *-pre trials load,
            # its recorded results do not (the pretraining would train again)
            pending = {name for name, s in states.items() if s.state == "pending"}
            adopt_runs(trials, pending, paths.run_dir, sources,
                       lambda t: _expected_config(t, paths), write)
            states = {t.name: trial_state(t, paths) for t in trials}
            pending = {name for name, s in states.items() if s.state == "pending"}
            adopt_results(trials, pending, paths.result_dir, sources, _recorded, write)
            states = {t.name: trial_state(t, paths) for t in trials}
        todo, modules = _plan(trials, states, paths)
        todo_names = {t.name for t in todo}
        summary.skipped = [t.name for t in trials if t.name not in todo_names]
        display = Display({t.name: states[t.name].frames for t in trials},
                          sum(t.frames for t in trials), progress, write)
        selected = f" (of {len(every)}, --only)" if len(trials) < len(every) else ""
        display.line(f"sweep {experiment.name}: {len(trials)} trials{selected}, "
                     f"{len(summary.skipped)} already done, {len(todo)} to run")
        for trial in trials:
            module = modules.get(trial.name)
            if module is not None and module != paths.run_dir(trial) / MODULE_FILE:
                display.line(f"{trial.name}: its module is not in runs/; using the shipped "
                             f"{module.stem}, which that run made")
        executor = executor or RayExecutor()
        order = EventOrder(display.event, display.line, hold=executor.hold)
        try:
            if todo:
                executor.subscribe(order.add)
                _drive(todo, modules, executor, paths, display, order, summary)
        finally:
            executor.close()
            order.flush(final=True)
            display.close()
    return summary


def _expected_config(trial: Trial, paths: SweepPaths) -> dict[str, Any]:
    """The config the sweep trains ``trial`` with, as a dict (for adopting runs)."""
    out = paths.run_dir(trial)
    module = out / PRETRAINED_FILE if trial.pretrained_from else None
    return trial.config(out, module).to_dict()


def _drive(todo: list[Trial], modules: dict[str, Path], executor: Executor, paths: SweepPaths,
           display: Display, order: EventOrder, summary: SweepSummary) -> None:
    """Submit every trial (dependants get their pretraining's handle) and record results;
    the lines about them go out through ``order``."""
    handles: dict[str, Any] = {name: executor.put(path.read_bytes())
                               for name, path in modules.items()}
    pending: dict[Any, Trial] = {}
    for trial in todo:
        dependency = handles.get(trial.pretrained_from) if trial.pretrained_from else None
        handle = executor.submit(trial, str(paths.run_dir(trial).resolve()), dependency)
        handles[trial.name] = handle
        pending[handle] = trial
    while pending:
        for handle in executor.wait(list(pending), timeout=0.5):
            trial = pending.pop(handle)
            result = executor.result(handle)
            if result.ok:
                _record(trial, result, paths)
                display.set_frames(trial.name, trial.frames)
                summary.finished.append(trial.name)
                what = f"{result.frames:,} frames in {result.seconds:.0f} s" if result.trained \
                    else "evaluated" if trial.evaluation else "recorded"
                order.finished(trial.name, f"done   {trial.name} ({what})")
            else:
                _record_failure(trial, result, paths)
                error = (result.error or "").strip().splitlines() or ["unknown error"]
                summary.failed[trial.name] = result.error or ""
                order.finished(trial.name, f"FAILED {trial.name}: {error[-1]} "
                               f"(traceback: {paths.run_dir(trial) / ERROR_FILE})")
        order.flush()


def sweep_status(experiment: Experiment, root: str | Path = ".",
                 only: Sequence[str] = ()) -> list[TrialState]:
    """Every trial's state (see :func:`trial_state`), pretraining first; ``only`` as in
    :func:`run_sweep`."""
    paths = SweepPaths.of(experiment, root)
    return [trial_state(t, paths) for t in select(expand(experiment), only)]


def format_status(experiment: Experiment, states: list[TrialState], root: str | Path = ".") -> str:
    """The ``ltlrl sweep --status`` table."""
    running = sweep_running(SweepPaths.of(experiment, root).runs)
    width = max(len(s.trial.name) for s in states)
    lines = [f"{experiment.name}: " + ("a sweep is running" if running else "no sweep running")]
    for s in states:
        frames = f"{s.frames:>12,} / {s.trial.frames:,} frames"
        needs = f" (needs {s.trial.pretrained_from})" if s.trial.pretrained_from and \
            s.state != "done" else ""
        detail = f": {s.detail}" if s.detail else f" ({s.remaining()})" if s.remaining() else ""
        lines.append(f"{s.trial.name:<{width}}  {s.state:<8} {frames}{needs}{detail}")
    kinds = ("done", "partial", "failed", "pending")
    counts = {k: sum(s.state == k for s in states) for k in kinds}
    lines.append(", ".join(f"{v} {k}" for k, v in counts.items()))
    return "\n".join(lines)
