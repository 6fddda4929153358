"""The parallel runners of `sweep`: a function over points in local
worker processes or on a dask cluster, each point's result or error kept
(split from `sweep` so that the ensembles, which `sweep` batches, can run
their members on the same backends)."""

from __future__ import annotations

import collections
import os
import pickle
import signal
import sys
import threading
import time
import traceback
import uuid


from .core.arrays import positive_float
from .sweep_points import _checked_result, _ColumnClash

__all__: list[str] = []


class SweepInterrupted(UserWarning):
    """Warned when Ctrl-C (KeyboardInterrupt) stops a sweep: the table holds
    the points done, the others are marked cancelled.  Turn it into an error
    with ``warnings.simplefilter('error', SweepInterrupted)`` to make a
    script stop instead."""


#: the error of the points that a Ctrl-C left undone
CANCELLED = "cancelled (sweep interrupted)"


def _describe(exc: BaseException) -> str:
    """An exception as a point's error: its type, message and where."""
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" ({tb[-1].filename}:{tb[-1].lineno})" if tb else ""
    return f"{type(exc).__name__}: {exc}{where}"


class _Call:
    """Picklable wrapper: runs the function on one point, never raises an
    Exception.  In this process KeyboardInterrupt and SystemExit pass (they
    are Ctrl-C and an exit); in a worker process (`isolated`) they are the
    point's error: Ctrl-C is handled by this process (the workers ignore
    SIGINT), so one raised there came from the function itself."""

    def __init__(self, function):
        self.function = function

    def __call__(self, point):
        try:
            return True, self.function(**point)
        except Exception as exc:          # reported with the point
            return False, _describe(exc)

    def isolated(self, point):
        try:
            return self(point)
        except (KeyboardInterrupt, SystemExit) as exc:
            return False, (f"{_describe(exc)} raised by the function at this "
                           "point (not a Ctrl-C of the sweep, which stops "
                           "it from the calling process)")


def _dump_result(out) -> bytes:
    """Pickle a point's ``(ok, value)`` for the way back (cloudpickle for
    what plain pickle cannot do); a value that neither can pickle becomes
    the point's error."""
    try:
        return pickle.dumps(out, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:
        pass
    try:
        import cloudpickle
        return cloudpickle.dumps(out, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:
        return pickle.dumps((False, f"result could not be pickled: "
                                    f"{type(exc).__name__}: {exc}"))


def _load_result(blob: bytes):
    try:
        return pickle.loads(blob)
    except Exception as exc:
        return False, (f"result could not be unpickled: "
                       f"{type(exc).__name__}: {exc}")


def _check_timeout(timeout):
    if timeout is None:
        return None
    return positive_float(timeout, "sweep: timeout (seconds per point, or "
                          "None for no limit)")


def _death_message(code) -> str:
    if code is None:
        return "worker died (exit code unknown)"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"worker died (exit code {code}: killed by {name})"
    return f"worker died (exit code {code})"


# ---------------------------------------------------------------- local pool
#
# One pipe per worker process; a worker runs the points it is sent in order,
# so the parent always knows which point each worker runs: a worker that dies
# or runs past the timeout costs that point only (the worker is replaced, and
# a point sent ahead to it goes to the next one), and Ctrl-C can kill the
# workers at once.  (concurrent.futures.ProcessPoolExecutor cannot do this:
# one dead worker breaks the whole pool, and it cannot stop a running call.)
# Protocol: the worker sends b"R" when it has loaded the function; the parent
# sends a point's index (8 bytes), the worker answers with the pickled
# (ok, value); an empty message asks the worker to exit.

_READY, _EXIT = b"R", b""

#: the longest the parent waits at once (seconds): a Ctrl-C that the system
#: hands to another thread (a notebook kernel has several) is seen by the
#: main thread only when it wakes up
_WAKE = 0.1

#: points that take less (seconds, lately) are sent to a worker one ahead
_AHEAD_BELOW = 0.1

#: a worker that dies before it is ready this many times stops the sweep's
#: launching: the points left are failed with the reason
_START_FAILURES = 3


def _mp_context():
    """The start method of the local workers: fork where there is one (the
    workers inherit the function and the points, nothing is pickled)."""
    import multiprocessing as mp
    return mp.get_context("spawn" if sys.platform == "win32" else "fork")


def _pickled_payload(call, points) -> bytes:
    """The function and the points for workers that do not inherit them
    (spawn), with cloudpickle; refused at once if they cannot be sent."""
    import cloudpickle
    try:
        cloudpickle.dumps(call)
    except Exception as exc:
        raise TypeError(
            f"the function cannot be sent to the worker processes: "
            f"{type(exc).__name__}: {exc}.  Make it picklable (a module-level "
            f"function, or a closure over picklable values), or use "
            f"backend='serial'") from exc
    try:
        return cloudpickle.dumps((call, points))
    except Exception as exc:
        raise TypeError(
            f"the parameter points cannot be sent to the worker processes: "
            f"{type(exc).__name__}: {exc}.  Use picklable values, or "
            f"backend='serial'") from exc


def _worker_main(conn, payload):
    """Body of a local worker process."""
    try:      # Ctrl-C in a terminal reaches the whole process group: the
        signal.signal(signal.SIGINT, signal.SIG_IGN)   # parent handles it
    except (ValueError, OSError):                      # pragma: no cover
        pass
    load_error = None
    try:
        if isinstance(payload, bytes):
            payload = pickle.loads(payload)
        call, points = payload
    except BaseException as exc:      # every point will say why
        load_error = (f"the worker process could not load the function: "
                      f"{type(exc).__name__}: {exc}")
    try:
        conn.send_bytes(_READY)
        while True:
            msg = conn.recv_bytes()
            if msg == _EXIT:
                return
            i = int.from_bytes(msg, "little")
            out = (False, load_error) if load_error else \
                call.isolated(points[i])
            conn.send_bytes(_dump_result(out))
    except (EOFError, OSError):       # the parent has gone
        return


class _Worker:
    __slots__ = ("proc", "conn", "queue", "t0", "ready", "retired")

    def __init__(self, ctx, payload):
        parent, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, payload),
                                name="wavecontrol-sweep-worker")
        self.proc.start()
        child.close()
        self.conn = parent
        self.queue = collections.deque()   # points sent; the first runs
        self.t0 = 0.0         # when the first started
        self.ready = False
        self.retired = False

    @property
    def index(self):
        """The point it runs (None: idle)."""
        return self.queue[0] if self.queue else None

    def run(self, i):
        if not self.queue:
            self.t0 = time.monotonic()
        self.queue.append(i)
        try:
            self.conn.send_bytes(i.to_bytes(8, "little"))
        except OSError:       # it died: its sentinel says so at the next wait
            pass

    def receive(self):
        """``('result', blob, seconds)``, ``('died', None, None)`` or
        ``('pending', None, None)`` (the ready message only, or nothing
        yet).  A result is that of the point first in the queue."""
        try:
            while self.conn.poll():
                msg = self.conn.recv_bytes()
                if not self.ready and msg == _READY:
                    self.ready, self.t0 = True, time.monotonic()
                    continue
                self.queue.popleft()
                now = time.monotonic()
                took, self.t0 = now - self.t0, now   # the next has started
                return "result", msg, took
        except (EOFError, OSError):
            return "died", None, None
        if not self.proc.is_alive():
            return "died", None, None
        return "pending", None, None

    def retire(self):
        self.retired = True
        try:
            self.conn.send_bytes(_EXIT)
        except OSError:
            pass

    def kill(self):
        try:
            self.proc.kill()
        except Exception:                               # pragma: no cover
            pass

    def reap(self):
        """Wait for the (exiting or killed) process; its exit code."""
        self.proc.join()
        code = self.proc.exitcode
        self.close()
        return code

    def close(self):
        try:
            self.conn.close()
            self.proc.close()
        except Exception:                               # pragma: no cover
            pass


def _shutdown(workers, kill):
    """Stop the workers: ask them to exit (or kill them), then reap them."""
    try:
        for w in workers:
            if kill:
                w.kill()
            elif not w.retired:
                w.retire()
        deadline = time.monotonic() + 5.0
        for w in workers:
            w.proc.join(max(0.0, deadline - time.monotonic()))
            if w.proc.exitcode is None:
                w.kill()
                w.proc.join()
            w.close()
    except BaseException:     # a second Ctrl-C: kill what is left, go
        for w in workers:
            w.kill()
        raise


def _run_local(call, points, n_workers, progress, timeout):
    """Run the points on a pool of local processes; the results (None for a
    point not done) and whether Ctrl-C stopped the run."""
    from multiprocessing.connection import wait
    ctx = _mp_context()
    if ctx.get_start_method() == "fork":
        payload = (call, points)
    else:
        payload = _pickled_payload(call, points)
    n = len(points)
    results: list = [None] * n
    todo = collections.deque(range(n))
    workers: list[_Worker] = []
    start_failures = 0
    typical = None            # seconds a point takes, lately
    ok = False

    def feed(w):
        # short points are sent one ahead, so that the worker goes on
        # without waiting for this process (a round trip costs milliseconds
        # when the cores are all busy); long ones one at a time, so that no
        # point waits behind a long one while another worker is idle
        ahead = (typical is not None and typical < _AHEAD_BELOW
                 and len(todo) > len(workers))
        while todo and (not w.queue or (ahead and len(w.queue) < 2)):
            w.run(todo.popleft())
        if not w.queue:
            w.retire()

    def replace(w):
        todo.extendleft(reversed(w.queue))     # sent but not started
        w.queue.clear()
        workers.remove(w)
        if todo:
            nw = _Worker(ctx, payload)
            workers.append(nw)
            feed(nw)

    def finish(i, res):
        results[i] = _checked_result(points[i], res)
        progress.update(1)

    try:
        for _ in range(min(n_workers or os.cpu_count() or 1, n)):
            workers.append(_Worker(ctx, payload))
        for w in workers:
            feed(w)
        while True:
            busy = [w for w in workers if w.queue]
            if not busy:
                break
            clock = [w.t0 for w in busy if w.ready]
            wait_for = _WAKE
            if timeout is not None and clock:
                wait_for = min(wait_for, max(
                    0.0, min(clock) + timeout - time.monotonic()))
            ready = set(wait([o for w in busy
                              for o in (w.conn, w.proc.sentinel)], wait_for))
            for w in busy:
                if w.conn in ready or w.proc.sentinel in ready:
                    i = w.index
                    state, blob, took = w.receive()
                    if state == "pending":
                        continue
                    if state == "result":
                        typical = took if typical is None else (
                            0.7 * typical + 0.3 * took)
                        finish(i, _load_result(blob))
                        feed(w)
                    elif w.ready:
                        w.queue.popleft()
                        finish(i, (False, _death_message(w.reap())))
                        replace(w)
                    else:               # died while starting: not the point
                        why = _death_message(w.reap())
                        start_failures += 1
                        if start_failures >= _START_FAILURES:
                            todo.extendleft(reversed(w.queue))
                            w.queue.clear()
                            while todo:
                                finish(todo.popleft(), (
                                    False, "worker process could not start: "
                                    f"{why}"))
                        replace(w)
                elif (timeout is not None and w.ready
                      and time.monotonic() - w.t0 >= timeout):
                    w.kill()
                    w.reap()
                    finish(w.queue.popleft(),
                           (False, f"timed out after {timeout:g} s"))
                    replace(w)
        ok = True
        return results, False
    except KeyboardInterrupt:
        return results, True
    finally:
        _shutdown(workers, kill=not ok)


# ---------------------------------------------------------------------- dask

class _DaskTask:
    """One point on a dask worker: the pickled ``(ok, value)`` (pickled here,
    so that an unpicklable result is the point's error, not the sweep's).
    With a timeout the function runs in a thread of its own, left running
    past the timeout (a thread cannot be stopped)."""

    def __init__(self, call, timeout):
        self.call, self.timeout = call, timeout

    def __call__(self, point):
        if self.timeout is None:
            return _dump_result(self.call.isolated(point))
        box = []

        def run():
            box.append(self.call.isolated(point))

        th = threading.Thread(target=run, daemon=True,
                              name="wavecontrol-sweep-point")
        th.start()
        th.join(self.timeout)
        if not th.is_alive():
            return _dump_result(box[0])
        return _dump_result((False, f"timed out after {self.timeout:g} s"))


def _dask_error(exc) -> str:
    killed: tuple[type[BaseException], ...] = ()
    try:
        from distributed.scheduler import KilledWorker
        killed = (KilledWorker,)
    except ImportError:                                 # pragma: no cover
        pass
    if isinstance(exc, killed):
        return ("worker died (exit code not reported by dask: KilledWorker, "
                "the dask worker process running this point died)")
    return f"dask: {type(exc).__name__}: {exc}"


def _run_dask(call, points, n_workers, scheduler, progress, timeout):
    """Run the points on a dask cluster; the results (None for a point not
    done) and whether Ctrl-C stopped the run."""
    try:
        import dask
        from dask.distributed import Client, LocalCluster, as_completed
        from distributed.scheduler import KilledWorker
    except ImportError as exc:                  # pragma: no cover
        raise ImportError("backend='dask' needs dask.distributed: install "
                          "the extra with pip install 'wavecontrol[dask]'"
                          ) from exc
    import cloudpickle
    task = _DaskTask(call, timeout)
    try:
        cloudpickle.dumps(task)
    except Exception as exc:
        raise TypeError(
            f"the function cannot be sent to the dask workers: "
            f"{type(exc).__name__}: {exc}.  Make it picklable (a module-level "
            f"function, or a closure over picklable values), or use "
            f"backend='serial'") from exc
    cluster = None
    if scheduler is None:
        # our own cluster: a worker death fails the point at once (no
        # retries, each of which costs a worker restart)
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
            cluster = LocalCluster(
                n_workers=n_workers or os.cpu_count() or 1,
                threads_per_worker=1, processes=True,
                # a free port: None still binds the default 8787 in recent
                # distributed releases, which warns when 8787 is taken
                dashboard_address=":0")
        client = Client(cluster)
        own = True
    elif isinstance(scheduler, str):
        client, own = Client(scheduler), True
    else:
        client, own = scheduler, False
    n = len(points)
    results: list = [None] * n
    tag = f"wavecontrol-sweep-{uuid.uuid4().hex}"
    running: dict = {}            # key -> (index, future)

    def one_pass(indices, isolated, final, suffix):
        """Run the points `indices`; those whose worker died, unless
        `final` (then failed with the death).  `isolated`: no more points in
        flight than the cluster's threads, so that each runs at once and a
        dying worker takes only the point it ran."""
        todo = collections.deque(indices)
        slots, checked = len(todo), -1.0
        died = []

        def top_up():
            nonlocal slots, checked
            if isolated and time.monotonic() - checked > 1.0:
                slots = max(1, sum(client.nthreads().values()))
                checked = time.monotonic()
            take = [todo.popleft() for _ in range(min(len(todo), slots -
                                                       len(running)))]
            if take:
                fs = client.map(task, [points[i] for i in take],
                                key=[f"{tag}-{i}{suffix}" for i in take])
                for i, f in zip(take, fs):
                    running[f.key] = (i, f)
                done.update(fs)

        # (results gathered as they come, in the background)
        done = as_completed(with_results=True, raise_errors=False)
        top_up()
        while running:
            f, blob = next(done)
            i, _ = running.pop(f.key)
            if f.status != "finished":
                checked = -1.0    # a worker may have gone: count again
            top_up()
            try:
                if f.status != "finished":
                    f.result()    # raises the task's error
                results[i] = _load_result(blob)
            except KilledWorker as exc:
                if final:
                    results[i] = (False, _dask_error(exc))
                else:
                    died.append(i)
            except Exception as exc:
                results[i] = (False, _dask_error(exc))
            f.release()
            results[i] = _checked_result(points[i], results[i])
            if results[i] is not None:
                progress.update(1)
        return died

    try:
        # all points at once; a worker that died may have held points queued
        # behind the one that killed it, and dask fails them all alike: they
        # run again, isolated
        again = one_pass(range(n), isolated=False, final=False, suffix="")
        if again:
            one_pass(again, isolated=True, final=True, suffix="-again")
        return results, False
    except (KeyboardInterrupt, _ColumnClash) as exc:
        try:
            client.cancel([f for _, f in running.values()])
        except BaseException:                           # pragma: no cover
            pass
        if isinstance(exc, _ColumnClash):
            raise
        return results, True
    finally:
        if own:
            client.close()
        if cluster is not None:
            cluster.close()
