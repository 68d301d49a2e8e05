import os

import pytest
import torch as th

# Two cores in CI: keep torch from oversubscribing them when pytest-xdist runs two workers.
th.set_num_threads(1)
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


@pytest.fixture(autouse=True)
def _deterministic_torch():
    th.use_deterministic_algorithms(False)
    yield
