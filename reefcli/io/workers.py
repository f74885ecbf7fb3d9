"""Worker processes of the stages that fan out (decode, bake): how many, and that they never
outlive the command that started them.

    jobs = worker_count(args.jobs, report)          # 0: one per core; never more than cores
    ProcessPoolExecutor(jobs, initializer=die_with_parent)
"""

from __future__ import annotations

import os
import signal

PR_SET_PDEATHSIG = 1  # linux/prctl.h


def cores() -> int:
    if hasattr(os, "sched_getaffinity"):
        return max(len(os.sched_getaffinity(0)), 1)
    return os.cpu_count() or 1


def worker_count(requested: int, report=None) -> int:
    """``requested`` workers (0: one per core), at most one per core: more would only
    queue the same work and hold its memory (a warning says so)."""
    have = cores()
    if not requested:
        return have
    if requested > have:
        if report is not None:
            report.warn(f"--jobs {requested}: this machine has {have} cores; using {have}")
        return have
    return int(requested)


def die_with_parent() -> None:
    """In a worker: the kernel kills it when its parent dies, even by SIGKILL (Linux;
    elsewhere a no-op), so a killed command leaves no workers behind."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        return
    if os.getppid() == 1:  # the parent died before the call: nobody to wait for
        os._exit(1)
