"""Engines that run a sweep's tasks: in process, on a local process pool, or on Ray."""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from testbed.errors import InputError
from testbed.studies.execute import execute, init_worker

# --- engines -------------------------------------------------------------------------------------


def serial_engine(tasks: list[dict[str, Any]], stop: Callable[[], bool]) -> Iterator[dict[str, Any]]:
    for task in tasks:
        if stop():
            return
        yield execute(task, should_stop=stop)


def pool_engine(tasks: list[dict[str, Any]], workers: int, stop: Callable[[], bool],
                 log: Path | None = None, fn: Callable[[dict[str, Any]], dict[str, Any]] | None = None,
                 ) -> Iterator[dict[str, Any]]:
    """A process pool (forkserver, else spawn) with at most ``workers`` tasks in flight.

    A worker that dies (a crash in native code, the kernel's OOM killer) breaks the pool: the tasks
    in flight then are run again one at a time in a fresh pool, so that the one that kills its
    worker is the one marked failed and the others complete. ``fn`` replaces :func:`execute`
    (a module-level function, for tests).
    """
    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    ctx = mp.get_context(method)
    if method == "forkserver":
        ctx.set_forkserver_preload(["testbed.studies.execute", "testbed.api"])
    event = ctx.Event()
    queue = list(tasks)
    suspects: list[dict[str, Any]] = []  # in flight when a worker died: run again alone
    while (queue or suspects) and not stop():
        solo = bool(suspects)
        limit = 1 if solo else workers
        source = suspects if solo else queue
        pool = ProcessPoolExecutor(max_workers=limit, mp_context=ctx, initializer=init_worker,
                                   initargs=(event, None if log is None else str(log), os.getpid()))
        inflight: dict[Future[dict[str, Any]], dict[str, Any]] = {}
        broken = False
        try:
            while (source or inflight) and not broken:
                while source and len(inflight) < limit and not stop():
                    task = source.pop(0)
                    inflight[pool.submit(fn or execute, task)] = task
                if stop():
                    event.set()  # the runs in flight stop at their next sample
                if not inflight:
                    break
                done, _ = wait(list(inflight), timeout=0.2, return_when=FIRST_COMPLETED)
                lost = []
                for fut in sorted(done, key=lambda f: inflight[f]["index"]):
                    task = inflight.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        lost.append(task)
                        continue
                    yield result
                if broken:
                    lost += list(inflight.values())
                    inflight.clear()
                    if stop():
                        break
                    if solo:
                        for task in lost:
                            yield crashed_row(task)
                    else:
                        suspects.extend(sorted(lost, key=lambda t: t["index"]))
        except BaseException:
            event.set()
            raise
        finally:
            pool.shutdown(wait=not broken, cancel_futures=True)


def crashed_row(task: dict[str, Any]) -> dict[str, Any]:
    row = {"index": task["index"], "status": "failed", "passed": False, "success": False, "wall_s": None,
           "message": "the worker process died while running it (a crash in native code or out of memory)"}
    row.update({m: None for m in task["metrics"]})
    return {"row": row, "summary": None}


def ray_engine(tasks: list[dict[str, Any]], address: str | None, workers: int | None,
                stop: Callable[[], bool]) -> Iterator[dict[str, Any]]:
    ray = import_ray()
    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False)
    try:
        yield from ray_tasks(ray, tasks, workers, stop)
    finally:
        if started:
            ray.shutdown()


def ray_tasks(ray: Any, tasks: list[dict[str, Any]], workers: int | None,
               stop: Callable[[], bool]) -> Iterator[dict[str, Any]]:
    limit = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    remote = ray.remote(num_cpus=1, max_retries=1)(ray_execute)
    queue = list(tasks)
    inflight: dict[Any, dict[str, Any]] = {}
    cancelled = False
    while queue or inflight:
        while queue and len(inflight) < limit and not stop():
            task = dict(queue.pop(0), return_summary=True)
            inflight[remote.remote(task)] = task
        if stop() and not cancelled:
            for ref in inflight:
                ray.cancel(ref)
            cancelled = True
        if not inflight:
            break
        done, _ = ray.wait(list(inflight), num_returns=1, timeout=0.2)
        for ref in done:
            task = inflight.pop(ref)
            try:
                yield ray.get(ref)
            except Exception as exc:
                if cancelled or type(exc).__name__ in ("TaskCancelledError",):
                    continue
                row = crashed_row(task)
                row["row"]["message"] = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
                yield row


def ray_execute(task: dict[str, Any]) -> dict[str, Any]:
    return execute(task, should_stop=lambda: False)


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError("--engine ray needs Ray, the optional extra 'ray': pip install 'formation-testbed[ray]' "
                         "(or pip install 'ray[default]')", file="--engine") from None
    return ray
