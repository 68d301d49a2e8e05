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


@pytest.fixture(autouse=True, scope="session")
def _sb3_logdir(tmp_path_factory):
    # SB3's default logger makes an empty tempdir/SB3-<time> folder each time a model starts learning (thousands in a
    # test run, also in the command line's subprocesses, which inherit the variable): one folder instead, kept by pytest
    os.environ.setdefault("SB3_LOGDIR", str(tmp_path_factory.mktemp("sb3_logdir")))
    yield
