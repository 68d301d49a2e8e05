"""Which pickled objects in a saved model zip or VecNormalize file may be loaded without trusting the file.

SB3 stores parts of a model zip (the policy class, the spaces, the schedules, ``policy_kwargs``) and whole
VecNormalize files as pickles (cloudpickle), and unpickling runs whatever callables a pickle names, so loading a
file from someone else can run their code. :func:`refused_global` unpickles with an allowlist: the classes of SB3,
sb3-contrib, sb3-pgx, rl-zoo3, Gymnasium's spaces, torch's modules and optimisers and numpy's random generators,
numpy's scalar types, and the few numpy and standard-library callables that arrays, dtypes and containers need.
Anything else (a function, such as a lambda schedule, or ``os.system``) is refused before it is called.
"""

from __future__ import annotations

import importlib
import io
import pickle
from typing import Any

#: packages whose classes a model may name (a class, not a function: constructing it runs only that package's code)
TRUSTED_CLASS_PACKAGES = (
    "stable_baselines3.",
    "sb3_contrib.",
    "sb3_pgx.",
    "rl_zoo3.",
    "gymnasium.spaces.",
    "torch.nn.modules.",
    "torch.optim.",
    "numpy.random.",
)
#: callables that numpy arrays, dtypes, random generators and standard containers are rebuilt with
TRUSTED_CALLABLES = {
    f"{module}.{name}" for module in ("numpy.core.multiarray", "numpy._core.multiarray") for name in ("_reconstruct", "scalar")
} | {
    "numpy.core.numeric._frombuffer",
    "numpy._core.numeric._frombuffer",
    "numpy.dtype",
    "numpy.ndarray",
    "numpy.random._pickle.__generator_ctor",
    "numpy.random._pickle.__bit_generator_ctor",
    "numpy.random._pickle.__randomstate_ctor",
    "numpy.random.bit_generator.__pyx_unpickle_SeedSequence",
    "collections.OrderedDict",
    "collections.deque",
    "builtins.set",
    "builtins.frozenset",
    "builtins.slice",
    "builtins.complex",
    "builtins.bytearray",
}


class RefusedGlobal(pickle.UnpicklingError):
    """A pickle names a callable outside the allowlist."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.name = name


class AllowlistUnpickler(pickle.Unpickler):
    """An unpickler that resolves only the allowlisted callables and trusted packages' classes."""

    def find_class(self, module: str, name: str) -> Any:
        qualified = f"{module}.{name}"
        if qualified in TRUSTED_CALLABLES:
            return super().find_class(module, name)
        if qualified.startswith(TRUSTED_CLASS_PACKAGES) and "." not in name:
            found = getattr(importlib.import_module(module), name, None)
            if isinstance(found, type):
                return found
        if module == "numpy" and "." not in name:  # numpy's scalar types (e.g. an action noise's float32 dtype)
            import numpy as np

            found = getattr(np, name, None)
            if isinstance(found, type) and issubclass(found, (np.generic, np.dtype)):
                return found
        raise RefusedGlobal(qualified)


def refused_global(data: bytes) -> str | None:
    """The first callable that loading pickle ``data`` would need and the allowlist refuses (``None``: it loads)."""
    try:
        AllowlistUnpickler(io.BytesIO(data)).load()
    except RefusedGlobal as refused:
        return refused.name
    return None
