"""Natural-gradient machinery: flat parameters, conjugate gradient, Fisher-vector products, step sizes.

The natural gradient F⁻¹g is never formed explicitly: conjugate gradient (CG) solves F x = g using only
products F v, and F v is the Hessian-vector product of the mean KL(π_old ‖ π_θ) at θ = θ_old (where the
KL's Hessian equals the Fisher information), computed by double back-propagation
(Schulman's Deep RL Bootcamp lecture; the course slides "Trust Region Policy Optimization").
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import NamedTuple

import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn

MatVec = Callable[[th.Tensor], th.Tensor]


# ---------------------------------------------------------------------- flat parameter helpers
def flat_params(params: Iterable[nn.Parameter]) -> th.Tensor:
    """All parameters concatenated into one detached vector."""
    return th.cat([p.detach().reshape(-1) for p in params])


def set_flat_params(params: Sequence[nn.Parameter], flat: th.Tensor) -> None:
    """Write a flat vector (as produced by :func:`flat_params`) back into ``params``."""
    total = sum(p.numel() for p in params)
    if total != flat.numel():
        raise ValueError(f"flat vector has {flat.numel()} entries, parameters have {total}")
    offset = 0
    with th.no_grad():
        for p in params:
            n = p.numel()
            p.copy_(flat[offset : offset + n].view_as(p))
            offset += n


def flat_grad(
    output: th.Tensor, params: Sequence[nn.Parameter], retain_graph: bool = False, create_graph: bool = False
) -> th.Tensor:
    """Gradient of a scalar ``output`` w.r.t. ``params`` as one vector (zeros for unused parameters)."""
    grads = th.autograd.grad(output, params, retain_graph=retain_graph, create_graph=create_graph, allow_unused=True)
    return th.cat([(th.zeros_like(p) if g is None else g).reshape(-1) for g, p in zip(grads, params)])


def actor_parameters(policy: ActorCriticPolicy) -> list[nn.Parameter]:
    """Parameters that shape the action distribution (the natural step moves these and only these).

    For SB3 actor-critic policies: the policy features extractor, the policy MLP, the action head and the
    (state-independent) log-std. A features extractor shared with the value function belongs to the actor,
    as in sb3-contrib's TRPO; the critic is then fitted with those parameters frozen.
    """
    modules: list[nn.Module] = [policy.pi_features_extractor, policy.mlp_extractor.policy_net, policy.action_net]
    params: list[nn.Parameter] = [p for m in modules for p in m.parameters()]
    if isinstance(getattr(policy, "log_std", None), nn.Parameter):
        params.append(policy.log_std)
    unique: dict[int, nn.Parameter] = {id(p): p for p in params}
    return list(unique.values())


def critic_parameters(policy: ActorCriticPolicy) -> list[nn.Parameter]:
    """Every policy parameter that is not an actor parameter (value network and value head)."""
    actor = {id(p) for p in actor_parameters(policy)}
    return [p for p in policy.parameters() if id(p) not in actor]


# ---------------------------------------------------------------------- conjugate gradient
class CGResult(NamedTuple):
    """Outcome of :func:`conjugate_gradient`.

    :param solution: approximate solution x of A x = b
    :param residual_norm: ‖b - A x‖ at the end
    :param iterations: CG iterations performed
    :param breakdown: True if a non-positive (or non-finite) curvature pᵀAp was met; ``solution`` is then the
        last iterate before it
    """

    solution: th.Tensor
    residual_norm: float
    iterations: int
    breakdown: bool


def conjugate_gradient(matvec: MatVec, b: th.Tensor, max_iter: int = 10, residual_tol: float = 1e-10) -> CGResult:
    """Solve A x = b for symmetric positive-definite A given only ``matvec(v) = A v``.

    :param matvec: the matrix-vector product
    :param b: right-hand side
    :param max_iter: iteration cap (CG is exact after dim(b) iterations in exact arithmetic)
    :param residual_tol: stop once the residual norm ‖b - A x‖ is at most this
    """
    x = th.zeros_like(b)
    r = b.clone()
    p = b.clone()
    rr = th.dot(r, r)
    iterations, breakdown = 0, False
    for _ in range(max_iter):
        if rr.sqrt() <= residual_tol:
            break
        ap = matvec(p)
        curvature = th.dot(p, ap)
        if not (th.isfinite(curvature) and curvature > 0):
            breakdown = True
            break
        alpha = rr / curvature
        x = x + alpha * p
        r = r - alpha * ap
        rr_new = th.dot(r, r)
        p = r + (rr_new / rr) * p
        rr = rr_new
        iterations += 1
    return CGResult(solution=x, residual_norm=float(rr.sqrt()), iterations=iterations, breakdown=breakdown)


# ---------------------------------------------------------------------- Fisher-vector product
def fisher_vector_product(mean_kl: th.Tensor, params: Sequence[nn.Parameter], damping: float = 0.0) -> MatVec:
    """Damped Fisher-vector product v ↦ (F + damping·I) v from the mean KL.

    :param mean_kl: mean over states of KL(π_old ‖ π_θ), with π_old a constant snapshot of the current policy
        and π_θ live, so that its Hessian at θ_old is the Fisher information of the policy
    :param params: the parameters F is taken over (the actor's)
    :param damping: Tikhonov damping added to F (makes CG well posed where F is singular)
    :return: a function computing the product (the graph is kept, so it can be called repeatedly)
    """
    if damping < 0:
        raise ValueError(f"damping must be >= 0, got {damping}")
    grad_kl = flat_grad(mean_kl, params, retain_graph=True, create_graph=True)

    def product(vector: th.Tensor) -> th.Tensor:
        return flat_grad(th.dot(grad_kl, vector.detach()), params, retain_graph=True) + damping * vector

    return product


# ---------------------------------------------------------------------- step sizes
def kl_step_size(direction: th.Tensor, fisher_direction: th.Tensor, target_kl: float) -> float:
    """Scale β such that the quadratic KL model ½ (βx)ᵀF(βx) equals ``target_kl``: β = sqrt(2δ / xᵀFx).

    Returns ``nan`` when xᵀFx is not positive (callers treat a non-finite step as "skip").
    """
    curvature = float(th.dot(direction, fisher_direction))
    if not curvature > 0:
        return float("nan")
    return (2.0 * target_kl / curvature) ** 0.5
