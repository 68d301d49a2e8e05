"""The Table V configuration of "Planetary Lander Using Phasic Policy Gradient Algorithm" configuration, on LunarLander-v3.

The paper's actor is Linear-Tanh-Linear-Tanh-Linear-ReLU with two heads (action logits and an
auxiliary value); its critic is a separate Linear-Tanh-Linear network. Table V: learning rate 5e-4,
lambda 0.90, gamma 0.95, one policy iteration per phase, 6 auxiliary epochs, Adam, 5000 episodes.
The paper does not give layer widths or the rollout length; we use 64 units and SB3's 2048 steps.

    python examples/ppg_planetary_lander_table5.py --timesteps 1500000
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from torch import nn

from sb3_pgx import PPG
from sb3_pgx.ppg import PPGPolicy


class SeedActorCritic(nn.Module):
    """Actor trunk Tanh-Tanh-ReLU and critic trunk Tanh, in SB3's ``MlpExtractor`` interface."""

    def __init__(self, features_dim: int, hidden: int = 64):
        super().__init__()
        self.policy_net = nn.Sequential(
            nn.Linear(features_dim, hidden),
            nn.Tanh(),
            nn.Linear(hidden, hidden),
            nn.Tanh(),
            nn.Linear(hidden, hidden),
            nn.ReLU(),
        )
        self.value_net = nn.Sequential(nn.Linear(features_dim, hidden), nn.Tanh())
        self.latent_dim_pi = hidden
        self.latent_dim_vf = hidden

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self.value_net(features)


class SeedPolicy(PPGPolicy):
    """PPG policy with the paper's networks; action head and aux value head sit on the actor trunk."""

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = SeedActorCritic(self.features_dim)


TABLE_V = dict(
    learning_rate=5e-4,
    aux_learning_rate=5e-4,
    gae_lambda=0.90,
    gamma=0.95,
    n_policy_iterations=1,  # "Policy Phase Iterations 1"
    n_epochs=1,  # E_pi
    n_value_epochs=1,  # E_V
    n_aux_epochs=6,  # "Auxiliary Phase Iterations 6"
    beta_clone=1.0,
)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--timesteps", type=int, default=1_500_000, help="the paper trains for 5000 episodes")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    args = parser.parse_args()
    th.set_num_threads(1)  # small networks: about as fast on one CPU thread, much faster on a busy machine

    env = make_vec_env("LunarLander-v3", n_envs=1, seed=args.seed)
    model = PPG(SeedPolicy, env, verbose=1, seed=args.seed, **TABLE_V)
    model.learn(args.timesteps, progress_bar=True)
    model.save("ppg_planetary_lander_table5")
    mean, std = evaluate_policy(model, Monitor(gym.make("LunarLander-v3")), n_eval_episodes=20, deterministic=True)
    print(f"Table V configuration: mean return {mean:.1f} +/- {std:.1f} over 20 episodes")


if __name__ == "__main__":
    main()
