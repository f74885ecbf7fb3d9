"""`--scheduler`: where a tiled build's tasks run.

- ``local`` or ``local:N``: a Dask LocalCluster on this machine, N worker processes (default:
  one per core) of one thread each;
- ``tcp://HOST:PORT``: the scheduler of a running Dask cluster. Its workers need reefcli
  installed (the same version) and the workspace's folder at the same path: they read their
  inputs from it and write each tile's files into it (docs/cluster.md).

The runner gives each task a key of its own (the run's token, the stage, the step, the
tile), so several builds can share one cluster. Dask reruns the tasks of a worker that dies;
they are pure functions of their inputs, so the bytes do not change.
"""

from __future__ import annotations

import logging
import os
import uuid
from contextlib import contextmanager

from reefcli.errors import ReefError

# Each worker runs one task at a time on one core: numba's own threads would fight the
# other workers for the cores.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1"}


def parse_scheduler(text: str) -> tuple[str, int | str]:
    """("local", workers) or ("tcp", address)."""
    if text == "local" or text.startswith("local:"):
        count = text.partition(":")[2]
        if count == "":
            return "local", max(1, os.cpu_count() or 1)
        if not count.isdigit() or not 1 <= int(count) <= 1024:
            raise ReefError(f"--scheduler {text!r}: expected local:N with N from 1 to 1024 "
                            f"workers")
        return "local", int(count)
    if text.startswith("tcp://") and ":" in text[len("tcp://"):]:
        host, _, port = text[len("tcp://"):].rpartition(":")
        if host and port.isdigit():
            return "tcp", text
    raise ReefError(f"--scheduler {text!r}: expected local, local:N or tcp://HOST:PORT")


class DaskRunner:
    """Tasks on a Dask cluster (the interface of reefcli.simulate.tiled.Serial)."""

    def __init__(self, client):
        self.client = client
        self.token = uuid.uuid4().hex[:12]
        self.homes: dict[str, str] = {}  # tile name -> the worker its tasks prefer

    def place(self, weights: dict[str, float]) -> None:
        """Spread the tiles over the workers by their weight (wet cells), heaviest first
        onto the least loaded worker: a step ends when its slowest worker does, and Dask
        alone would keep each tile where its first task happened to run. A preference, not
        a rule: a tile whose worker is lost runs on another."""
        workers = sorted(self.client.scheduler_info().get("workers", {}))
        if not workers:
            return
        load = dict.fromkeys(workers, 0.0)
        for name in sorted(weights, key=lambda n: (-weights[n], n)):
            w = min(workers, key=lambda a: (load[a], a))
            self.homes[name] = w
            load[w] += weights[name]

    @property
    def workers(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def submit(self, key: str, fn, *args, tile: str | None = None):
        home = self.homes.get(tile) if tile is not None else None
        return self.client.submit(fn, *args, key=f"reefcli-{self.token}-{key}", pure=False,
                                  workers=[home] if home else None,
                                  allow_other_workers=True if home else False)

    def gather(self, handles: list) -> list:
        return self.client.gather(handles)


@contextmanager
def open_runner(spec: str | None):
    """A runner for ``spec`` (None: this process, reefcli.simulate.tiled.Serial)."""
    if spec is None:
        from reefcli.simulate.tiled import Serial

        yield Serial()
        return
    kind, where = parse_scheduler(spec)
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.worker.daemon": False,
                          "distributed.scheduler.allowed-failures": 5}):
        if kind == "local":
            cluster = LocalCluster(n_workers=where, threads_per_worker=1, processes=True,
                                   dashboard_address=None, env=dict(WORKER_ENV),
                                   silence_logs=logging.ERROR)
            try:
                with Client(cluster) as client:
                    yield DaskRunner(client)
            finally:
                cluster.close()
        else:
            try:
                client = Client(where, timeout="10s")
            except OSError as e:
                raise ReefError(f"--scheduler {spec}: no Dask scheduler answers there ({e})") \
                    from None
            with client:
                yield DaskRunner(client)
