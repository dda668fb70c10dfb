"""Running the evaluations: in-process, on a local process pool, or on a Dask cluster.

Every task is :func:`amdesign.optimize.evaluation.evaluate_tasks` (a few designs), or one
of the checks of the recommendation (:mod:`amdesign.optimize.checks`) — pure functions
with seeded sampling — so where they run does not change what they return; results are
put back into task order, and the search asks for the same designs in the same order
wherever they run (NSGA-II is seeded), so a local pool and Dask give the same result bit
for bit. One pool or cluster serves the whole run. Every evaluation runs with one BLAS/OpenMP thread
(:data:`amdesign.threads.SINGLE_THREAD_ENV`: the processes are the parallelism, and the
results do not depend on where they run): pool and LocalCluster workers are started with
``OMP_NUM_THREADS`` etc. = 1, and ``workers=1`` runs in this process only when it was
started that way. ``progress(done, total)`` is called in the calling process as
evaluations finish (never inside workers).
"""

from __future__ import annotations

import contextlib
import os
import time
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

from amdesign.design import Design
from amdesign.errors import AmdesignError, InvalidValue
from amdesign.optimize.checks import bound_flags, local_check, robustness, verify
from amdesign.optimize.evaluation import evaluate_design
from amdesign.optimize.result import OptimizeResult
from amdesign.optimize.rule import front, pick, requirements
from amdesign.optimize.search import Evaluator, grid_search, nsga2_search
from amdesign.optimize.space import DesignSpace, OptimizeOptions
from amdesign.optimize.variables import design_values, key
from amdesign.threads import SINGLE_THREAD_ENV

Progress = Callable[[int, int], None]
CONNECT_TIMEOUT_S = 10.0
"""How long ``--dask ADDRESS`` waits for the scheduler, s."""


@contextlib.contextmanager
def single_threaded_children():
    """Environment for worker processes started inside: one BLAS/OpenMP thread each (the
    processes are the parallelism; two BLAS threads per process on two cores made a 20 x 20
    run 40 % slower). The parent's environment is restored afterwards."""
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
    os.environ.update(SINGLE_THREAD_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def single_threaded_here() -> bool:
    """True when this process was started with one BLAS/OpenMP thread (the environment
    variables are read when numpy and scipy load their BLAS)."""
    return all(os.environ.get(k) == "1" for k in SINGLE_THREAD_ENV)


def _worker_init() -> None:
    """Pool worker start-up: the heavy imports, once per process."""
    import amdesign.fullsystem  # noqa: F401  # lazy: the worker's heavy imports, at its start
    import amdesign.optimize.space  # noqa: F401  # lazy: as above
    import amdesign.sizing.selection  # noqa: F401  # lazy: as above


def _ready() -> None:
    """A task that does nothing: sent once per worker so that they all start at once."""


Task = tuple[Callable, tuple]
"""A picklable function and its arguments."""


class _InProcess:
    """Runs tasks here, one after the other."""

    workers = 1
    name = "in-process"

    def map(self, tasks: Sequence[Task], progress: Progress | None = None) -> list:
        out = []
        for fn, args in tasks:
            out.append(fn(*args))
            if progress:
                progress(len(out), len(tasks))
        return out


class _Pool:
    """A spawned process pool (one BLAS thread per process), alive for the whole run."""

    name = "process pool"

    def __init__(self, workers: int) -> None:
        import multiprocessing as mp

        self.workers = workers
        # Spawned, not forked: this process may hold threads (rich, BLAS). The pool starts
        # its processes on demand: the single-thread environment stays for its whole life.
        self._env = single_threaded_children()
        self._env.__enter__()
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                        initializer=_worker_init)
        # one task per worker now: no worker is idle yet, so each submit starts a process
        # and they all import at once (on demand, the second would start only when the
        # grid is submitted, after the first has imported and evaluated the reference)
        for _ in range(workers):
            self.pool.submit(_ready)

    def map(self, tasks: Sequence[Task], progress: Progress | None = None) -> list:
        out: list = [None] * len(tasks)
        try:
            futures = {self.pool.submit(fn, *args): i for i, (fn, args) in enumerate(tasks)}
            for done, f in enumerate(as_completed(futures), start=1):
                out[futures[f]] = f.result()
                if progress:
                    progress(done, len(tasks))
        except BaseException:  # Ctrl-C, SIGTERM, an error: stop now, not after every task
            _stop_pool(self.pool)
            raise
        return out

    def close(self) -> None:
        try:
            self.pool.shutdown()
        finally:
            self._env.__exit__(None, None, None)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued tasks and end the running ones at once."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public handle
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        proc.terminate()
    for proc in processes:
        proc.join(timeout=2)
    for proc in processes:  # one that did not take SIGTERM (still starting, or the signal
        if proc.is_alive():  # blocked in it) is killed: stopping must not wait on a worker
            proc.kill()
            proc.join(timeout=2)


class _Dask:
    """A Dask client: a new LocalCluster (``"local"``) or a scheduler address."""

    def __init__(self, address: str, workers: int | None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - dask is a dependency
            raise AmdesignError("--dask needs dask.distributed installed") from None
        self.cluster = None
        if address == "local":
            with single_threaded_children():
                self.cluster = LocalCluster(n_workers=workers or (os.cpu_count() or 1),
                                            threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=50)
            self.client = Client(self.cluster)
            self.name = "dask LocalCluster"
        else:
            try:
                self.client = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
            except (OSError, TimeoutError, ValueError) as err:
                raise AmdesignError(f"--dask {address}: cannot connect to the scheduler "
                                    f"({err})") from None
            self.name = f"dask {address}"
        self.workers = len(self.client.scheduler_info().get("workers", {}))
        self.run_id = uuid.uuid4().hex
        self.count = 0

    def map(self, tasks: Sequence[Task], progress: Progress | None = None) -> list:
        from distributed import as_completed as dask_completed

        futures = []
        for fn, args in tasks:
            futures.append(self.client.submit(fn, *args, key=f"amdesign-{self.run_id}-"
                                              f"{self.count}", pure=False))
            self.count += 1
        index = {f.key: i for i, f in enumerate(futures)}
        out: list = [None] * len(tasks)
        for done, f in enumerate(dask_completed(futures), start=1):
            out[index[f.key]] = f.result()
            if progress:
                progress(done, len(tasks))
        return out

    def close(self) -> None:
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


@contextlib.contextmanager
def runner(workers: int, dask: str | None):
    """Where the tasks run: in this process (``workers`` 1, single-threaded here), a local
    process pool, or Dask (see :func:`run_optimize`)."""
    if dask is not None:
        r = _Dask(dask, workers)
    elif workers <= 1 and single_threaded_here():
        r = _InProcess()
    else:
        # One BLAS thread per evaluation everywhere (the same numbers wherever it runs):
        # even one worker runs in a fresh single-threaded process unless this one is.
        r = _Pool(max(1, workers))
    try:
        yield r
    finally:
        if not isinstance(r, _InProcess):
            r.close()


VERIFY_TRIES = 3
"""Recommendations re-assessed at the re-assessment's samples at most: a design that fails
there is rejected (never picked or moved to again) and the next is re-assessed; the third
re-assessed design stays the recommendation even when it fails (its FAILs are shown)."""


def expected_total(space: DesignSpace, opts: OptimizeOptions, design: Design) -> int:
    """The designs the search evaluates (the progress and its ETA count these): the
    default design and the grid's designs (each once), or NSGA-II's population times its
    generations (at most; duplicates are evaluated once)."""
    own = key(space.values(design_values(design)))
    if space.method == "grid":
        return len({own} | {key(c) for c in space.candidates()})
    return 1 + opts.population * opts.generations


def run_optimize(design: Design, space: DesignSpace, opts: OptimizeOptions,
                 workers: int | None = None, dask: str | None = None,
                 progress: Progress | None = None) -> OptimizeResult:
    """The default design (its figures set the default requirements), the search (grid or
    NSGA-II), the pick (:data:`~amdesign.optimize.space.RULE`), its local-optimum check,
    bound flags, re-assessment at the report's samples and robustness band.

    ``dask``: None for a local process pool of ``workers`` processes (default: all cores;
    1 runs in this process when it is single-threaded), ``"local"`` for a new
    ``LocalCluster``, or a scheduler address ``tcp://host:port``. ``progress(done,
    total)`` counts designs evaluated against :func:`expected_total` (grown when passed).
    """
    opts.check()
    opts = opts.for_design(design)
    space.check_band(opts.height_band_m)
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InvalidValue("workers", workers, "must be a whole number >= 1")
    t0 = time.perf_counter()
    total = [expected_total(space, opts, design)]

    def tick(done: int) -> None:
        total[0] = max(total[0], done)
        if progress:
            progress(done, total[0])

    own = space.values(design_values(design))
    n = min(workers or (os.cpu_count() or 1), total[0])
    with runner(n, dask) as run:
        ev = Evaluator(design, opts, run, tick)
        ref = ev([own])[0]
        given = run.map([(evaluate_design, (design, own, opts, False))])[0]
        req = requirements(opts, ref, design.platform.payload_limit_kg)
        gens = 0
        if space.method == "grid":
            grid_search(space, ev)
        else:
            gens = nsga2_search(space, ev, req, opts, seeds=[own])
        evals = ev.evaluations
        searched = len(evals)
        if progress:  # the count the summary states
            progress(searched, searched)
        ev.progress = None  # the checks' few designs are not counted
        inside = {i for i, e in enumerate(evals) if space.inside(e.values)}
        outside = set(range(len(evals))) - inside
        best_i = pick(evals, req, opts, exclude=outside)
        local = rob = verified = None
        bounds: list[dict] = []
        rejected: list[dict] = []
        gone: set[tuple] = set()  # keys of the designs rejected at the re-assessment
        checked = 0
        while best_i is not None:
            best, local = local_check(space, evals[best_i], ev, req, opts, exclude=gone)
            if opts.verify_samples <= 0:
                break
            fails = run.map([(verify, (design, best, opts))])[0]
            checked += 1
            verified = {"samples": opts.verify_samples, "fails": fails, "checked": checked,
                        "rejected": len(rejected), "cap": VERIFY_TRIES}
            if not fails or checked >= VERIFY_TRIES:
                break  # at the cap, the last re-checked design stays, its FAILs shown
            rejected.append({"values": best.values, "fails": fails})
            gone.add(key(best.values))
            evals = ev.evaluations
            outside = {i for i, e in enumerate(evals)
                       if not space.inside(e.values) or key(e.values) in gone}
            best_i = pick(evals, req, opts, exclude=outside)
        if verified is not None:
            verified["rejected"] = len(rejected)
            verified["recommended_fails"] = best_i is not None and bool(verified["fails"])
        if best_i is not None:
            bounds = bound_flags(space, best, ev, req, opts)
            rob = run.map([(robustness, (design, best, opts))])[0]
        evals = ev.evaluations
        keys = [e.values for e in evals]
        best_i = None if best_i is None else keys.index(best.values)
        inside_evals = [e if space.inside(e.values) and key(e.values) not in gone else None
                        for e in evals]
        fr = front([e for e in inside_evals if e is not None], req, opts, space)
        index = [i for i, e in enumerate(inside_evals) if e is not None]
        executor, workers_used = run.name, run.workers
    return OptimizeResult(
        space=space, options=opts, requirements=req, evaluations=evals,
        front=[index[i] for i in fr], best=best_i, reference=ref, given=given, local=local,
        bounds=bounds, robustness=rob, verified=verified, rejected=rejected,
        generations=gens, searched=searched, wall_time_s=time.perf_counter() - t0,
        executor=executor, workers=workers_used, design_name=design.name)
