"""NPG with a linear softmax policy on CartPole-v1: the classroom case of the course
slides "Trust Region Policy Optimization".

The policy has no hidden layers, π(a|s) = softmax(W s + b), so the Fisher matrix is small (2 x 5 weights
and biases = 10 parameters) and the natural gradient F⁻¹g can be checked by hand; the critic keeps a
64-64 MLP.

    python examples/npg_linear_cartpole.py --timesteps 100000
"""

import argparse

import gymnasium as gym
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_pgx import NPG
from sb3_pgx.common.natural import actor_parameters


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--timesteps", type=int, default=100_000, help="environment steps to train for")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    args = parser.parse_args()
    th.set_num_threads(1)  # small networks: about as fast on one CPU thread, much faster on a busy machine

    env = make_vec_env("CartPole-v1", n_envs=2, seed=args.seed)
    model = NPG(
        "MlpPolicy",
        env,
        n_steps=1024,
        target_kl=0.02,
        policy_kwargs=dict(net_arch=dict(pi=[], vf=[64, 64])),
        verbose=1,
        seed=args.seed,
    )
    n_actor = sum(p.numel() for p in actor_parameters(model.policy))
    print(f"linear softmax policy: {n_actor} parameters")
    model.learn(args.timesteps, progress_bar=True)
    mean, std = evaluate_policy(model, Monitor(gym.make("CartPole-v1")), n_eval_episodes=20)
    print(f"linear NPG on CartPole-v1: mean return {mean:.1f} +/- {std:.1f} over 20 episodes")


if __name__ == "__main__":
    main()
