import os
import tempfile
import warnings

import pytest

from mixervib import HalfCar, load_params
from mixervib.errors import ImplausibleParameterWarning

# the loops generated per shape go to a folder of this run, not the user's cache; and the
# suite runs the blocked engine (the reference) unless a test asks for the generated loop
# (tests/test_generated_kernels.py), so that no test's digits depend on which shapes an
# earlier test compiled, and no background compilation competes with the suite
os.environ.setdefault("MIXERVIB_CACHE_DIR", tempfile.mkdtemp(prefix="mixervib-test-cache-"))
os.environ.setdefault("MIXERVIB_GENERATED", "off")


@pytest.fixture(scope="session")
def paper_params():
    return load_params(preset="paper")


@pytest.fixture(scope="session")
def typical_params():
    return load_params(preset="typical")


@pytest.fixture(scope="session")
def paper(paper_params):
    return HalfCar(paper_params)


@pytest.fixture(scope="session")
def typical(typical_params):
    return HalfCar(typical_params)


@pytest.fixture(params=["paper", "typical"], scope="session")
def car(request):
    return HalfCar(load_params(preset=request.param))


def quiet(fn, *args, **kwargs):
    """Call ``fn`` with implausibility warnings silenced (for deliberately odd trucks)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        return fn(*args, **kwargs)


@pytest.fixture(scope="session")
def reference():
    """``reference(key, make)``: a reference solution made once per key in a process (a
    slow Radau one that both nonlinear integrators are checked against; ``--dist loadfile``
    keeps a file's tests in one process)."""
    made = {}

    def get(key, make):
        if key not in made:
            made[key] = make()
        return made[key]

    return get
