"""A `dask worker --preload` for tests/test_cluster.py: test-only faults inside a real worker.

- A job whose shipped files contain CRASH_MARKER kills its worker process (os._exit, as a
  segfault or the OOM killer would: no exception, no reply).
- RIGC_TEST_FAKE_VERSION=V makes the worker report rigc V (a worker with another rigc).
"""

from __future__ import annotations

import os

import rigc
from rigc.ci import sandbox

CRASH_MARKER = b"# rigc-test: crash the worker"

if os.environ.get("RIGC_TEST_FAKE_VERSION"):
    rigc.__version__ = os.environ["RIGC_TEST_FAKE_VERSION"]

# Dask may import a preload more than once in a process: wrap the original only.
_execute = sandbox.__dict__.setdefault("_test_original_execute", sandbox.execute)


def _crashing_execute(fn, job, packed, worker):
    if any(CRASH_MARKER in data for data in packed.files.values()):
        os._exit(70)
    return _execute(fn, job, packed, worker)


sandbox.execute = _crashing_execute
