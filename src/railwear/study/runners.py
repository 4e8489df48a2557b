"""Sweep runners: serial, local processes (the default) and a Dask cluster.

A runner takes tasks ``(key, case, want_history)`` and calls ``on_result(key, outcome)`` in the
coordinating process as each case finishes, in completion order; the coordinator writes the
outcome to the case store at once. :func:`run_case` is what runs on a worker: it never raises,
a failing evaluator gives ``{"status": "failed", "error": "<Type>: <message>"}``.
"""

from __future__ import annotations

import multiprocessing
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from railwear.errors import InputError
from railwear.study.evaluators import Evaluator
from railwear.study.history import history_to_bytes

Task = tuple[str, dict[str, Any], bool]

#: Set by the command line's SIGINT / SIGTERM handler (:func:`request_stop`). A signal that
#: arrives while compiled (numba) code runs surfaces as a ``SystemError`` of the dispatcher
#: instead of ``KeyboardInterrupt``; with this flag set, :func:`run_case` re-raises it as
#: ``KeyboardInterrupt`` instead of recording the running case as failed.
STOP_REQUESTED = False


def request_stop(signum: int = 0, frame: Any = None) -> None:
    """Signal handler: remember the request and raise ``KeyboardInterrupt``."""
    global STOP_REQUESTED
    STOP_REQUESTED = True
    raise KeyboardInterrupt


def _interrupted(exc: BaseException) -> bool:
    seen = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return STOP_REQUESTED


def _worker_init() -> None:
    """Worker processes ignore SIGINT: the coordinating process handles Ctrl-C and terminates
    them, so no worker records its running case as failed."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
OnResult = Callable[[str, dict[str, Any]], None]


def run_case(evaluator: Evaluator, case: dict[str, Any], want_history: bool = False
             ) -> dict[str, Any]:
    """Evaluate one case; return ``{"status", "responses", "error", "wall_s", "history"}``.

    ``history`` is the patch history serialised as ``.npz`` bytes
    (:func:`railwear.study.history.history_to_bytes`, data only) when the evaluator returned
    one.
    Responses must be finite numbers; anything else is a failure of the case.
    """
    t0 = time.perf_counter()
    try:
        out = dict(evaluator(case, want_history))
        hist = out.pop("_patch_history", None)
        responses: dict[str, float] = {}
        for k, v in out.items():
            fv = float(v)
            if fv != fv or fv in (float("inf"), float("-inf")):
                raise ValueError(f"response {k} is not finite ({v!r})")
            responses[k] = fv
        return {"status": "done", "responses": responses, "error": None,
                "wall_s": time.perf_counter() - t0,
                "history": None if hist is None else history_to_bytes(hist)}
    except Exception as exc:  # noqa: BLE001 - a failing case is recorded, the sweep goes on
        if _interrupted(exc):
            raise KeyboardInterrupt from exc
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno})" if tb else ""
        return {"status": "failed", "responses": None,
                "error": f"{type(exc).__name__}: {exc}{where}",
                "wall_s": time.perf_counter() - t0, "history": None}


class SerialRunner:
    """Run the cases one after the other in this process."""

    name = "serial"

    def __init__(self, evaluator: Evaluator) -> None:
        self.evaluator = evaluator

    def run(self, tasks: Sequence[Task], on_result: OnResult) -> None:
        for key, case, wh in tasks:
            on_result(key, run_case(self.evaluator, case, wh))

    def describe(self) -> dict[str, Any]:
        return {"runner": self.name, "workers": 1}


class ProcessRunner:
    """Local worker processes (``concurrent.futures`` with the ``forkserver`` start method).

    At most ``4 * workers`` cases are in flight (queued or running), so a kill loses at most
    those, never a finished one. A worker process
    that dies takes its case with it: that case is recorded as failed and the pool restarted.
    """

    name = "processes"

    def __init__(self, evaluator: Evaluator, workers: int) -> None:
        self.evaluator = evaluator
        self.workers = max(1, int(workers))

    def describe(self) -> dict[str, Any]:
        return {"runner": self.name, "workers": self.workers}

    def run(self, tasks: Sequence[Task], on_result: OnResult) -> None:
        todo = list(tasks)[::-1]
        ctx = multiprocessing.get_context("forkserver")
        while todo:
            pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx,
                                       initializer=_worker_init)
            inflight: dict[Any, str] = {}
            broken = False
            try:
                while todo or inflight:
                    while todo and len(inflight) < 4 * self.workers:
                        key, case, wh = todo.pop()
                        inflight[pool.submit(run_case, self.evaluator, case, wh)] = key
                    finished, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
                    for fut in finished:
                        key = inflight.pop(fut)
                        try:
                            res = fut.result()
                        except BrokenProcessPool:
                            broken = True
                            res = {"status": "failed", "responses": None, "history": None,
                                   "error": "BrokenProcessPool: the worker process running "
                                            "this case died", "wall_s": None}
                        on_result(key, res)
                    if broken:
                        for key in inflight.values():
                            on_result(key, {"status": "failed", "responses": None,
                                            "history": None, "wall_s": None,
                                            "error": "BrokenProcessPool: the worker process "
                                                     "pool died while this case ran"})
                        inflight.clear()
                        break
            except BaseException:
                # interrupted (signal, Ctrl-C): stop at once; finished cases are already stored,
                # the running ones are abandoned (their workers are terminated, not awaited)
                procs = list((getattr(pool, "_processes", None) or {}).values())
                pool.shutdown(wait=False, cancel_futures=True)
                for proc in procs:
                    proc.terminate()
                raise
            pool.shutdown(wait=not broken, cancel_futures=True)


class DaskRunner:
    """A Dask distributed cluster: ``address`` of a running scheduler (``tcp://host:port``), or
    ``None``/``"local"`` to start a ``LocalCluster`` of ``workers`` single-threaded processes."""

    name = "dask"

    def __init__(self, evaluator: Evaluator, address: str | None = None, workers: int = 2
                 ) -> None:
        self.evaluator = evaluator
        self.address = None if address in (None, "", "local") else address
        self.workers = max(1, int(workers))

    def describe(self) -> dict[str, Any]:
        return {"runner": self.name, "scheduler": self.address or "local",
                "workers": None if self.address else self.workers}

    def check(self, timeout_s: float = 10.0) -> None:
        """A scheduler address must answer within ``timeout_s`` (an InputError otherwise),
        checked before the study writes anything."""
        if self.address is None:
            return
        from distributed import Client

        try:
            Client(self.address, timeout=timeout_s).close()
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler: no Dask scheduler answers at {self.address!r} "
                             f"within {timeout_s:g} s ({type(exc).__name__})") from None

    def run(self, tasks: Sequence[Task], on_result: OnResult) -> None:
        from distributed import Client, LocalCluster, as_completed

        cluster = None
        if self.address is None:
            cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(self.address)
        try:
            ev = client.scatter(self.evaluator, broadcast=True)
            futs = []
            keys = {}
            for key, case, wh in tasks:
                f = client.submit(run_case, ev, case, wh, pure=False, key=f"railwear-{key}")
                futs.append(f)
                keys[f.key] = key
            for fut in as_completed(futs):
                key = keys[fut.key]
                try:
                    res = fut.result()
                except Exception as exc:  # noqa: BLE001 - e.g. a worker killed by the OS
                    res = {"status": "failed", "responses": None, "history": None,
                           "wall_s": None, "error": f"{type(exc).__name__}: {exc} (dask)"}
                on_result(key, res)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def make_runner(evaluator: Evaluator, *, workers: int | None = None,
                scheduler: str | None = None) -> SerialRunner | ProcessRunner | DaskRunner:
    """``--scheduler ADDR`` (or ``local``) -> Dask; ``--workers 1`` -> serial; else processes
    (default: as many workers as CPU cores)."""
    if scheduler:
        return DaskRunner(evaluator, scheduler, workers or 2)
    n = workers if workers is not None else (multiprocessing.cpu_count() or 1)
    if n <= 1:
        return SerialRunner(evaluator)
    return ProcessRunner(evaluator, n)
