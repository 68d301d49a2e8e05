"""Interval estimates for benchmark reports, as Agarwal et al. recommend ("Deep Reinforcement Learning at the Edge of
the Statistical Precipice", NeurIPS 2021).

With the few seeds a CPU benchmark affords, point estimates alone mislead: every estimate here comes with a 95%
percentile bootstrap confidence interval, stratified over tasks (runs are resampled with replacement within each
task, as in the paper), and each report says how many runs it rests on. The bootstrap uses a fixed seed, so a
report rebuilds to the same digits.

The definitions are the paper's and its ``rliable`` package's: the interquartile mean is the 25% trimmed mean over
all runs and tasks, the probability of improvement is the Mann-Whitney U statistic per task (ties count half)
averaged over tasks. ``rliable`` 1.2.0 itself installs, but does not import next to pandas 3 (its ``arch``
dependency, capped below 8, fails at import), hence this small implementation, tested against hand-computed values.

Scores are arrays of shape ``(runs, tasks)``: one final evaluation return per seed and env.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

REPS = 10_000  # bootstrap replications
SEED = 0
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its 95% confidence interval ``[low, high]``."""

    value: float
    low: float
    high: float

    def format(self, digits: int = 1) -> str:
        return f"{self.value:.{digits}f} [{self.low:.{digits}f}, {self.high:.{digits}f}]"


def as_scores(scores: np.ndarray | list) -> np.ndarray:
    """``scores`` as a finite ``(runs, tasks)`` float array (a 1-D array is one task)."""
    matrix = np.asarray(scores, dtype=float)
    matrix = matrix.reshape(-1, 1) if matrix.ndim == 1 else matrix
    if matrix.ndim != 2 or matrix.size == 0:
        raise ValueError(f"scores must be a non-empty (runs, tasks) array, got shape {np.shape(scores)}")
    if not np.isfinite(matrix).all():
        raise ValueError("scores must be finite")
    return matrix


def resample(scores: np.ndarray, rng: np.random.RandomState, reps: int = REPS) -> np.ndarray:
    """``reps`` stratified bootstrap samples of ``scores``, shape ``(reps, runs, tasks)``: each task's runs are drawn
    with replacement from that task's runs."""
    runs, tasks = scores.shape
    rows = rng.randint(0, runs, size=(reps, runs, tasks))
    return np.take_along_axis(np.broadcast_to(scores, (reps, runs, tasks)), rows, axis=1)


def interquartile_mean(scores: np.ndarray) -> np.ndarray:
    """The 25% trimmed mean over runs and tasks of the last two axes (one value per leading index)."""
    flat = np.sort(scores.reshape(*scores.shape[:-2], -1), axis=-1)
    cut = int(0.25 * flat.shape[-1])
    return flat[..., cut : flat.shape[-1] - cut].mean(axis=-1)


def improvement_probability(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 for a run X of ``x`` and a run Y of ``y`` on the same task, averaged over tasks; for
    ``(..., runs, tasks)`` arrays, one value per leading index."""
    wins = (x[..., :, None, :] > y[..., None, :, :]).mean(axis=(-3, -2))
    ties = (x[..., :, None, :] == y[..., None, :, :]).mean(axis=(-3, -2))
    return (wins + 0.5 * ties).mean(axis=-1)


def random_state() -> np.random.RandomState:
    """numpy's legacy generator: its stream is frozen across numpy releases, so reports rebuild to the same digits
    (a ``Generator``'s stream may change between releases)."""
    return np.random.RandomState(SEED)


def _interval(point: np.ndarray, samples: np.ndarray) -> Estimate:
    tail = 100 * (1 - CONFIDENCE) / 2
    low, high = np.percentile(samples, [tail, 100 - tail])
    return Estimate(float(point), float(low), float(high))


def _one_sample(scores: np.ndarray | list, statistic: Callable[[np.ndarray], np.ndarray]) -> Estimate:
    matrix = as_scores(scores)
    return _interval(statistic(matrix), statistic(resample(matrix, random_state())))


def mean(scores: np.ndarray | list) -> Estimate:
    """Mean over runs and tasks, with its CI."""
    return _one_sample(scores, lambda s: s.mean(axis=(-2, -1)))


def iqm(scores: np.ndarray | list) -> Estimate:
    """Interquartile mean, with its CI. With fewer than 4 scores nothing is trimmed: it is the mean."""
    return _one_sample(scores, interquartile_mean)


def probability_of_improvement(scores: np.ndarray | list, reference: np.ndarray | list) -> Estimate:
    """P(a run of ``scores`` beats a run of ``reference`` on the same task) averaged over tasks, with its CI (both
    sides resampled independently); the two arrays have the same tasks as columns."""
    x, y = as_scores(scores), as_scores(reference)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"scores and reference must cover the same tasks: {x.shape[1]} vs {y.shape[1]} columns")
    rng = random_state()
    return _interval(improvement_probability(x, y), improvement_probability(resample(x, rng), resample(y, rng)))
