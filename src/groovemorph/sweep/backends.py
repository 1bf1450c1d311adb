"""Where cases run: local worker processes (the default) or an existing Dask cluster.

Both call ``on_result(task, outcome)`` as cases finish, in completion order. Local pool: a
``ProcessPoolExecutor`` (spawn context). A worker that dies (killed, out of memory, crashed
NGSolve) breaks the pool; the cases that had started in it are run again, each alone in a
fresh one-process pool (resuming from their checkpoints), so the culprit is found and
recorded as failed after its second death while the innocent ones complete. Cases that had
not started are simply resubmitted. Dask: ``client.map`` + ``as_completed``; the scheduler
itself retries tasks of a dead worker and gives up with ``KilledWorker``.
"""
from __future__ import annotations

import dataclasses
import multiprocessing
import os
import time
import uuid
from collections import deque
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from .runner import finished, outcome, run_case, started_by


def default_workers() -> int:
    """Cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:   # not on Linux
        return max(1, os.cpu_count() or 1)


def died(detail: str) -> dict:
    return {"status": "failed", "error_type": "WorkerDied",
            "error": f"the worker process died while running this case ({detail}); "
                     f"rerun the sweep to resume it from its checkpoint"}


def crashed(exc) -> dict:
    from .cases import one_line

    # the type is its own column (error_type): the message alone here, or it reads twice
    return {"status": "failed", "error_type": type(exc).__name__, "error": one_line(exc) or repr(exc)}


def run_local(tasks, workers: int, on_result, runner=run_case) -> None:
    """Run ``tasks`` on ``workers`` local processes (0: one after another in this process)."""
    if workers == 0:
        for t in tasks:
            on_result(t, runner(t))
        return
    run_id = uuid.uuid4().hex[:12]
    queue, suspects, generation = deque(tasks), deque(), 0
    while queue or suspects:
        generation += 1
        token = f"{run_id}-{generation}"
        alone = not queue
        if alone:
            batch, n = [suspects.popleft()], 1
        else:
            batch, n = list(queue), workers
            queue.clear()
        lost = _pool_round(batch, n, token, on_result, runner)
        if lost and len(lost) == len(batch) and not any(started_by(t.out, token) for t in lost):
            from .spec import SweepError

            raise SweepError("the local worker processes died before starting any case "
                             "(cannot start Python/groovemorph in a subprocess?)")
        for task in lost:
            summary = finished(task.out)
            if summary is not None:           # it finished; only its answer was lost
                on_result(task, outcome(summary, task.out))
            elif not started_by(task.out, token):
                queue.append(task)            # never started: not its fault
            elif alone:
                on_result(task, died("twice: the second time alone in its pool"))
            else:
                suspects.append(task)         # started in a pool that broke: run it alone


#: how long an interrupted sweep waits for its workers to save their cases [s]
WORKER_SAVE_TIMEOUT = 60.0


def _worker_init() -> None:
    """In each worker: Ctrl-C is the sweep's to handle (it reaches the whole process group,
    and a second interrupt inside a case's saving would stop it), and SIGTERM outside a case
    ends the worker quietly; during a case, see :func:`_in_worker`."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _quit)


def _quit(signum, frame):
    os._exit(128 + signum)


def _in_worker(runner, task):
    """A case in a worker. SIGTERM (the pool's terminate, on an interrupted sweep) interrupts
    it once as Ctrl-C would, so simulate writes its summary ("interrupted") and checkpoint and
    a rerun resumes it (until 0.8.3 the case died with nothing written); later ones (the pool
    terminates the others again when one worker ends) are ignored while it saves; then the
    worker ends, so none outlives an interrupted sweep."""
    import signal

    def stop(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    try:
        return runner(task)
    except KeyboardInterrupt:
        os._exit(130)
    finally:
        signal.signal(signal.SIGTERM, _quit)


def _pool_round(batch, workers, token, on_result, runner) -> list:
    """Submit ``batch`` to a fresh pool; returns the tasks lost when the pool broke."""
    lost = []
    pool = ProcessPoolExecutor(max_workers=min(workers, len(batch)),
                               mp_context=multiprocessing.get_context("spawn"), initializer=_worker_init)
    try:
        futures = {pool.submit(_in_worker, runner, dataclasses.replace(t, token=token)): t for t in batch}
        for fut in as_completed(futures):
            task = futures[fut]
            try:
                result = fut.result()
            except BrokenProcessPool:
                lost.append(task)
                continue
            except Exception as exc:  # noqa: BLE001 -- the runner raised (it should not): record it
                result = crashed(exc)
            on_result(task, result)
    except BaseException:   # KeyboardInterrupt: stop the workers we started, then re-raise
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            proc.terminate()          # a worker's case saves its summary and checkpoint (_in_worker)
        deadline = time.monotonic() + WORKER_SAVE_TIMEOUT   # for them all, not each in turn
        for proc in procs:
            proc.join(timeout=max(0.0, deadline - time.monotonic()))
            if proc.is_alive():
                proc.kill()
        raise
    pool.shutdown(wait=True)
    return lost


def run_dask(tasks, scheduler, on_result, runner=run_case) -> None:
    """Run ``tasks`` on a Dask cluster: ``scheduler`` is an address ("tcp://host:8786") or a
    ``distributed.Client``. Every worker must see the case folders at the same path."""
    from .spec import SweepError

    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise SweepError("--scheduler needs dask.distributed: pip install 'groovemorph[sweep]'") from None
    own = isinstance(scheduler, str)
    if own:
        try:
            client = Client(scheduler, timeout="30s")
        except (OSError, TimeoutError, ValueError) as exc:   # ValueError: an address without its port
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    else:
        client = scheduler
    try:
        tasks = [dataclasses.replace(t, token="dask") for t in tasks]
        futures = client.map(runner, tasks, key=[f"groovemorph-case-{t.case_id}" for t in tasks])
        by_key = {f.key: t for f, t in zip(futures, tasks)}
        for fut in dask_completed(futures):
            task = by_key[fut.key]
            if fut.status == "error":
                exc = fut.exception()
                result = died(f"Dask gave up: {exc}") if type(exc).__name__ == "KilledWorker" else crashed(exc)
            else:
                result = fut.result()
            fut.release()
            on_result(task, result)
    finally:
        if own:
            client.close()
