"""Suite-wide test settings.

* the tests' folder is on sys.path, for the helpers the folders share.
* numpy floating-point trouble (invalid values, division by zero, overflow)
  raises ``FloatingPointError`` in every test instead of passing silently as
  a NaN or an inf; code that expects such values must say so with
  ``np.errstate``. Underflow stays ignored.
* matplotlib uses the non-interactive Agg backend (also in the scripts the
  tests start, through ``MPLBACKEND``).
* ``cluster`` and ``client``: a local Dask cluster of two worker processes and
  a client of it, one per test module that asks (skipped without distributed).
  ``fresh_client``: a cluster and client of its own for one test, for the tests that kill
  workers: no later test waits for a nanny to bring a killed worker back.
"""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ["MPLBACKEND"] = "Agg"

# The tests mirror the packages, one folder each; their shared helpers (browser.py, user_laws.py,
# make_engine_reference.py) and data/ stay here, at the root of the tests.
sys.path.insert(0, str(Path(__file__).parent))

FP_ERRORS = {"invalid": "raise", "divide": "raise", "over": "raise", "under": "ignore"}


@pytest.fixture(autouse=True)
def _raise_on_floating_point_errors():
    old = np.seterr(**FP_ERRORS)
    try:
        yield
    finally:
        np.seterr(**old)


#: The test clusters: two worker processes, the dashboard on a free port (none to collide on).
CLUSTER = dict(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(**CLUSTER) as lc:
        yield lc


@pytest.fixture(scope="module")
def client(cluster):
    from distributed import Client

    with Client(cluster) as c:
        yield c


@pytest.fixture
def fresh_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(**CLUSTER) as lc, distributed.Client(lc) as c:
        yield c
