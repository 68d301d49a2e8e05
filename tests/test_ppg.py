"""PPG's own behaviour: the phases of Algorithm 1, its losses, its configuration checks, and learning."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.distributions import StateDependentNoiseDistribution
from stable_baselines3.common.env_util import make_vec_env

from sb3_pgx import PPG
from sb3_pgx.common.distributions import kl_divergence
from sb3_pgx.common.natural import actor_parameters
from sb3_pgx.ppg.policies import ARCHITECTURES, PPGPolicy
from tests.envs import ACTION_SPACES, ToyEnv

SMALL = dict(n_steps=64, batch_size=32)


def cartpole(n_envs: int = 2, seed: int = 0):
    return make_vec_env("CartPole-v1", n_envs=n_envs, seed=seed)


def _ppo_and_ppg(ppo_policy, ppo_policy_kwargs, ppg_kwargs, **common):
    """PPO and PPG built and trained one after the other from the same seed (both draw from the global RNGs)."""
    common = dict(n_steps=64, batch_size=32, n_epochs=3, learning_rate=1e-3, ent_coef=0.01, seed=7, **common)
    ppo = PPO(ppo_policy, cartpole(seed=7), policy_kwargs=ppo_policy_kwargs, **common)
    initial_action_weight = ppo.policy.action_net.weight.detach().clone()
    ppo.learn(64 * 2 * 4)
    assert not th.equal(ppo.policy.action_net.weight, initial_action_weight), "PPO did not train"
    ppg = PPG("MlpPolicy", cartpole(seed=7), n_value_epochs=3, n_aux_epochs=0, **ppg_kwargs, **common)
    ppg.learn(64 * 2 * 4)
    return ppo, ppg


def _same_parameters(ppo, ppg) -> bool:
    # PPG's policy has the auxiliary head on top of SB3's layers (PPO on PPGPolicy has it too, unused)
    ppo_params = {k: v for k, v in ppo.policy.state_dict().items() if not k.startswith("aux_value_net.")}
    ppg_params = {k: v for k, v in ppg.policy.state_dict().items() if not k.startswith("aux_value_net.")}
    assert set(ppg_params) == set(ppo_params) and len(ppo_params) > 4
    return all(th.equal(ppg_params[key], ppo_params[key]) for key in ppo_params)


@pytest.mark.parametrize(
    ("ppo_policy", "ppo_policy_kwargs", "ppg_kwargs"),
    [
        # one network: PPO on PPG's own single-network policy
        (PPGPolicy, {"arch": "shared"}, {"arch": "shared"}),
        # two networks, clipped jointly as SB3's PPO does
        ("MlpPolicy", {"share_features_extractor": False}, {"arch": "dual", "clip_per_network": False}),
        # stock PPO("MlpPolicy"): SB3's shared-extractor layout
        ("MlpPolicy", {}, {"arch": "shared_extractor", "clip_per_network": False}),
    ],
)
def test_degenerates_to_ppo_parameter_for_parameter(ppo_policy, ppo_policy_kwargs, ppg_kwargs):
    """Without an aux phase, with E_pi == E_V and no target_kl, PPG is PPO (same seed -> same parameters)."""
    ppo, ppg = _ppo_and_ppg(ppo_policy, ppo_policy_kwargs, ppg_kwargs)
    assert _same_parameters(ppo, ppg)


def test_early_stop_keeps_value_epochs_unlike_ppo():
    # after PPO's early stop the whole iteration ends; PPG stops only the policy epochs, so the runs part
    kwargs = {"arch": "shared"}
    ppo, ppg = _ppo_and_ppg(PPGPolicy, kwargs, kwargs, target_kl=1e-9)
    assert not _same_parameters(ppo, ppg)
    # with a target_kl that never triggers, they are the same again
    ppo, ppg = _ppo_and_ppg(PPGPolicy, kwargs, kwargs, target_kl=1e9)
    assert _same_parameters(ppo, ppg)


def _policy_phase_gradients(monkeypatch, value_scale: float, **kwargs) -> list[th.Tensor]:
    """Gradients that reach the optimizer in the first policy-phase step, with the value targets scaled."""
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=1, n_aux_epochs=0, seed=3, **SMALL, **kwargs)
    model.learn(128)
    model.rollout_buffer.returns *= value_scale
    grads: list[th.Tensor] = []

    def record(*args, **kwargs):
        if not grads:
            grads.extend(p.grad.clone() for p in actor_parameters(model.policy) if p.grad is not None)

    monkeypatch.setattr(model.policy.optimizer, "step", record)
    model._train_policy_phase()
    return grads


def _total_norm(grads: list[th.Tensor]) -> float:
    return sum(float(g.norm()) ** 2 for g in grads) ** 0.5


@pytest.mark.parametrize("arch", ["dual", "detach"])
def test_value_error_does_not_scale_the_policy_gradient(monkeypatch, arch):
    # per-network clipping: the critic's gradient norm (here blown up by large value targets) leaves the policy's
    # gradient as it is; one joint norm shrinks it
    per_network = [_policy_phase_gradients(monkeypatch, scale, arch=arch) for scale in (1.0, 1000.0)]
    for small, large in zip(*per_network):
        th.testing.assert_close(small, large)
    joint = [_policy_phase_gradients(monkeypatch, scale, arch=arch, clip_per_network=False) for scale in (1.0, 1000.0)]
    assert _total_norm(joint[1]) < 0.1 * _total_norm(joint[0])


def test_max_grad_norm_none_does_not_clip(monkeypatch):
    clipped = _policy_phase_gradients(monkeypatch, 1.0, max_grad_norm=1e-6)
    free = _policy_phase_gradients(monkeypatch, 1.0, max_grad_norm=None)
    assert _total_norm(clipped) <= 1e-6 * 1.01
    assert _total_norm(free) > 1e-3


@pytest.mark.parametrize("arch", ["dual", "shared", "detach"])
def test_mlp_architectures(arch):
    model = PPG("MlpPolicy", cartpole(), arch=arch, **SMALL)
    policy = model.policy
    obs = th.as_tensor(np.stack([model.env.observation_space.sample() for _ in range(8)]))
    policy.predict_values(obs).sum().backward()
    trunk = list(policy.mlp_extractor.policy_net.parameters())
    trunk_grad = [p.grad for p in trunk if p.grad is not None and p.grad.abs().sum() > 0]
    value_layers = list(policy.mlp_extractor.value_net.parameters())
    if arch == "dual":
        # separate networks: the value loss reaches only the value network
        assert not trunk_grad and value_layers
    elif arch == "shared":
        # one trunk feeds every head, so the value loss trains it; the value head is a single Linear on it
        assert trunk_grad and not value_layers
    else:
        assert not trunk_grad and not value_layers
    groups = [{id(p) for p in group} for group in policy.network_parameters()]
    aux_head, value_head = policy.aux_value_net.weight, policy.value_net.weight
    if arch == "shared":
        assert len(groups) == 1 and len(groups[0]) == len(list(policy.parameters()))
    else:
        # the policy network with the auxiliary head, and the value network, each clipped on its own
        assert len(groups) == 2
        assert id(aux_head) in groups[0] and id(policy.action_net.weight) in groups[0] and id(value_head) in groups[1]
        assert all(id(p) in groups[0] for p in trunk) and not groups[0] & groups[1]


def test_mlp_architectures_train_differently():
    final = {}
    for arch in ("dual", "shared", "detach"):
        model = PPG("MlpPolicy", cartpole(seed=1), arch=arch, n_policy_iterations=1, n_aux_epochs=1, seed=1, **SMALL)
        model.learn(256)
        final[arch] = model.policy.action_net.weight.detach().clone()
    assert not th.equal(final["dual"], final["shared"])
    assert not th.equal(final["shared"], final["detach"])
    assert not th.equal(final["dual"], final["detach"])


def test_aux_losses_carry_one_half(monkeypatch):
    # L_joint + L_value at the first aux step (clone KL = 0) is ½·MSE(aux) + ½·MSE(value), as in the paper
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=1, n_aux_epochs=0, normalize_aux_targets=False, **SMALL)
    model.learn(128)
    model.n_aux_epochs = 1
    model.aux_batch_size = 128
    model.aux_buffer.add(model.rollout_buffer)
    batch = next(model.aux_buffer.get(128, shuffle=False))
    with th.no_grad():
        _, values, aux_values = model.policy.forward_aux(batch.observations)
    aux_error, value_error = aux_values.flatten() - batch.returns, values.flatten() - batch.returns
    expected = 0.5 * (aux_error**2).mean() + 0.5 * (value_error**2).mean()
    losses = []
    monkeypatch.setattr(model, "_optimizer_step", lambda optimizer, loss: losses.append(loss.item()))
    model._train_aux_phase()
    assert losses == [pytest.approx(expected.item(), rel=1e-5)]


def test_aux_phase_runs_every_n_policy_iterations_without_env_steps(monkeypatch):
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=3, n_aux_epochs=1, **SMALL)
    calls = []
    original = PPG._train_aux_phase

    def spy(self):
        calls.append((self.num_timesteps, len(self.aux_buffer), self.aux_buffer.n_rollouts))
        steps = self.num_timesteps
        original(self)
        assert self.num_timesteps == steps

    monkeypatch.setattr(PPG, "_train_aux_phase", spy)
    rollout = 64 * 2
    model.learn(7 * rollout)
    assert model.num_timesteps == 7 * rollout
    assert calls == [(3 * rollout, 3 * rollout, 3), (6 * rollout, 3 * rollout, 3)]
    assert model._phase_iteration == 1


def test_clone_kl_is_zero_at_first_aux_step():
    # one aux step over the whole buffer: the logged clone KL is measured before any aux update
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=1, n_aux_epochs=1, aux_batch_size=128, **SMALL)
    model.learn(128)
    assert model.logger.name_to_value["train/clone_kl"] == pytest.approx(0.0, abs=1e-7)
    assert model.logger.name_to_value["train/aux_value_loss"] > 0


def _aux_drift(beta_clone: float, action: str) -> float:
    """KL(policy before aux phase ‖ after) on the buffer states."""
    env = make_vec_env(lambda: ToyEnv(ACTION_SPACES[action]), n_envs=2, seed=0)
    model = PPG(
        "MlpPolicy",
        env,
        n_policy_iterations=1,
        n_aux_epochs=0,
        beta_clone=beta_clone,
        aux_learning_rate=3e-4,
        seed=0,
        policy_kwargs=dict(ortho_init=False),
        **SMALL,
    )
    model.learn(128)
    model.n_aux_epochs = 30
    model.aux_buffer.add(model.rollout_buffer)
    old = model._snapshot_policy()
    model._train_aux_phase()
    obs = next(model.aux_buffer.get(10_000, shuffle=False)).observations
    with th.no_grad():
        return kl_divergence(old, model.policy.get_distribution(obs)).mean().item()


@pytest.mark.parametrize("action", ["discrete", "box"])
def test_beta_clone_keeps_policy_through_aux_phase(action):
    free = _aux_drift(0.0, action)
    cloned = _aux_drift(1000.0, action)
    assert free > 1e-5, "without cloning the aux value loss should move the policy"
    assert cloned < 0.05 * free


def test_losses_fall_on_a_fixed_buffer():
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=1, n_aux_epochs=0, learning_rate=1e-3, **SMALL)
    model.learn(128)
    logged = model.logger.name_to_value
    # policy phase on the same rollout, repeatedly
    value_losses, pg_losses = [], []
    for _ in range(4):
        model._train_policy_phase()
        value_losses.append(logged["train/value_loss"])
        pg_losses.append(logged["train/policy_gradient_loss"])
    assert value_losses[-1] < value_losses[0]
    assert pg_losses[-1] < pg_losses[0]
    # aux phase on a fixed buffer, repeatedly
    model.n_aux_epochs = 3
    model.aux_buffer.add(model.rollout_buffer)
    aux_losses, aux_value = [], []
    for _ in range(3):
        model._train_aux_phase()
        aux_losses.append(logged["train/aux_value_loss"])
        aux_value.append(logged["train/aux_phase_value_loss"])
    assert aux_losses[-1] < aux_losses[0]
    assert aux_value[-1] < aux_value[0]


def test_value_epochs_only_move_value_network_in_dual_arch():
    model = PPG("MlpPolicy", cartpole(), n_epochs=0, n_value_epochs=2, n_aux_epochs=0, **SMALL)
    before = {k: v.clone() for k, v in model.policy.state_dict().items()}
    model.learn(128)
    after = model.policy.state_dict()
    changed = {k for k in before if not th.equal(before[k], after[k])}
    assert changed and all(k.startswith(("value_net", "mlp_extractor.value_net")) for k in changed), changed


@pytest.mark.parametrize("arch", ARCHITECTURES)
@pytest.mark.parametrize(("n_epochs", "n_value_epochs"), [(3, 1), (1, 3)])
def test_an_epoch_that_trains_one_loss_runs_only_its_network(monkeypatch, arch, n_epochs, n_value_epochs):
    """Past E_V only the policy's head runs, past E_pi only the value head, and the updates are those of running both
    (the other output adds nothing to the gradient): in every layout, and with gSDE on a Box space and an early stop
    of the policy epochs."""

    def trained(env, evaluate_both: bool, **kwargs) -> tuple[PPG, dict[str, int]]:
        model = PPG("MlpPolicy", env, n_epochs=n_epochs, n_value_epochs=n_value_epochs, n_aux_epochs=0, arch=arch,
                    seed=5, **SMALL, **kwargs)  # fmt: skip
        if evaluate_both:
            monkeypatch.setattr(model, "_evaluate", lambda data, policy, value: PPG._evaluate(model, data, True, True))
        model.learn(128)  # (one rollout: the counts below are of its training)
        calls = {"policy": 0, "value": 0}
        for name, net in (("policy", model.policy.action_net), ("value", model.policy.value_net)):
            net.register_forward_hook(lambda *_, name=name: calls.__setitem__(name, calls[name] + 1))
        model.train()
        return model, calls

    lean, calls = trained(cartpole(seed=5), evaluate_both=False)
    both, both_calls = trained(cartpole(seed=5), evaluate_both=True)
    minibatches = 128 // SMALL["batch_size"]
    assert calls == {"policy": n_epochs * minibatches, "value": n_value_epochs * minibatches}
    assert both_calls == {"policy": 3 * minibatches, "value": 3 * minibatches}
    assert _same_parameters(lean, both)
    # gSDE on a Box space, and an early stop (a tiny target_kl) that ends the policy epochs after their first minibatch
    box = dict(use_sde=True, target_kl=1e-12)
    lean, _ = trained(make_vec_env("Pendulum-v1", n_envs=2, seed=5), evaluate_both=False, **box)
    both, _ = trained(make_vec_env("Pendulum-v1", n_envs=2, seed=5), evaluate_both=True, **box)
    assert _same_parameters(lean, both)


def test_aux_buffer_keeps_image_dtype():
    env = make_vec_env(lambda: ToyEnv(ACTION_SPACES["discrete"], "image"), n_envs=2)
    model = PPG("CnnPolicy", env, n_policy_iterations=2, n_aux_epochs=1, **SMALL)
    model.learn(128)  # first rollout of a phase of two: stored, no aux phase yet
    assert model.aux_buffer.n_rollouts == 1
    assert model.aux_buffer.all_returns().shape == (128,)
    assert model.aux_buffer.observations.dtype == np.uint8


def test_gsde_noise_trains_and_the_aux_phase_clones_the_gsde_policy():
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    model = PPG("MlpPolicy", env, use_sde=True, sde_sample_freq=4, n_policy_iterations=2, n_aux_epochs=1, **SMALL)
    assert isinstance(model.policy.action_dist, StateDependentNoiseDistribution)
    log_std = model.policy.log_std.detach().clone()
    model.learn(256)  # 2 rollouts of 128 steps: one auxiliary phase
    assert model._n_aux_phases == 1
    clone_kl = model.logger.name_to_value["train/clone_kl"]
    assert np.isfinite(clone_kl) and clone_kl > 0  # the phase moved the gSDE policy away from its snapshot
    assert not th.equal(log_std, model.policy.log_std)  # gSDE's noise scales are trained
    assert all(th.isfinite(p).all() for p in model.policy.parameters())


def test_save_load_keeps_aux_optimizer_and_phase(tmp_path):
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=3, n_aux_epochs=1, **SMALL)
    model.learn(4 * 128)  # one aux phase done, one rollout into the next phase
    model.save(tmp_path / "ppg.zip")
    loaded = PPG.load(tmp_path / "ppg.zip", env=cartpole())
    assert loaded._phase_iteration == 1 and loaded._n_aux_phases == 1
    saved_state = model.aux_optimizer.state_dict()["state"]
    loaded_state = loaded.aux_optimizer.state_dict()["state"]
    assert saved_state.keys() == loaded_state.keys() and len(saved_state) > 0
    for key in saved_state:
        th.testing.assert_close(saved_state[key]["exp_avg"], loaded_state[key]["exp_avg"])
    loaded.learn(2 * 128, reset_num_timesteps=False)
    assert loaded._n_aux_phases == 2 and loaded._phase_iteration == 0


def test_aux_optimizer_kwargs_reach_the_aux_adam():
    assert PPG("MlpPolicy", cartpole(), **SMALL).aux_optimizer.defaults["eps"] == 1e-5
    model = PPG("MlpPolicy", cartpole(), aux_optimizer_kwargs=dict(eps=1e-8), **SMALL)
    assert model.aux_optimizer.defaults["eps"] == 1e-8
    with pytest.raises(TypeError, match="aux_optimizer_kwargs"):
        PPG("MlpPolicy", cartpole(), aux_optimizer_kwargs=1e-8, **SMALL)


def test_rollout_advantage_normalization_standardises_the_rollout_once(monkeypatch):
    model = PPG("MlpPolicy", cartpole(), advantage_normalization="rollout", n_aux_epochs=0, **SMALL)
    model.learn(128)
    model.rollout_buffer.advantages = model.rollout_buffer.advantages * 5 + 3
    seen = []
    original = PPG._optimizer_step

    def spy(self, optimizer, loss):
        seen.append(self.rollout_buffer.advantages.copy())
        original(self, optimizer, loss)

    import sb3_pgx.ppg.ppg as ppg_module

    real_normalized = ppg_module.normalized
    minibatch_flags = []

    def spy_normalized(advantages, enabled):
        minibatch_flags.append(enabled)
        return real_normalized(advantages, enabled)

    monkeypatch.setattr(PPG, "_optimizer_step", spy)
    monkeypatch.setattr(ppg_module, "normalized", spy_normalized)
    model._train_policy_phase()
    # standardised over the whole rollout before the first step; minibatches are then not re-standardised
    assert abs(seen[0].mean()) < 1e-5 and abs(seen[0].std() - 1) < 1e-4
    assert minibatch_flags and not any(minibatch_flags)
    with pytest.raises(ValueError, match="advantage_normalization"):
        PPG("MlpPolicy", cartpole(), advantage_normalization="batch", **SMALL)


def test_recommends_the_cpu_for_mlp_policies_on_a_gpu():
    # SB3 warns when an MLP policy is put on a GPU; PPG's MlpPolicy is PPGPolicy, not ActorCriticPolicy
    model = PPG("MlpPolicy", cartpole(), **SMALL)
    model.device = th.device("cuda")  # only the check reads it
    with pytest.warns(UserWarning, match="primarily intended to run on the CPU"):
        model._maybe_recommend_cpu()


def test_share_features_extractor_alone_selects_sb3s_layout():
    # SB3's keyword, as PPO users pass it: one features extractor, separate MLPs
    model = PPG("MlpPolicy", cartpole(), policy_kwargs=dict(share_features_extractor=True), **SMALL)
    assert model.arch == "shared_extractor" and model.policy.share_features_extractor
    assert len(list(model.policy.mlp_extractor.value_net.parameters())) > 0


def test_a_shared_cnn_is_one_clipping_group():
    # SB3's shared-extractor layout with a CNN: both losses train the CNN, so it is clipped as one network
    env = make_vec_env(lambda: ToyEnv(ACTION_SPACES["discrete"], "image"), n_envs=2)
    shared = PPG("CnnPolicy", env, policy_kwargs=dict(share_features_extractor=True), **SMALL)
    assert shared.arch == "shared_extractor" and len(shared.clipping_groups) == 1
    assert len(PPG("CnnPolicy", env, **SMALL).clipping_groups) == 2


def _as_saved_by_version_0_1(path, arch: str) -> None:
    """Rewrite a saved PPG zip's data as sb3-pgx 0.1 wrote it: no clip_per_network, its arch name."""
    import json
    import zipfile

    with zipfile.ZipFile(path) as archive:
        files = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(files["data"])
    for key in ("clip_per_network", "advantage_normalization", "aux_optimizer_kwargs"):
        data.pop(key)
    data["arch"] = arch
    data["policy_kwargs"]["arch"] = arch
    files["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as archive:
        for name, content in files.items():
            archive.writestr(name, content)


@pytest.mark.parametrize("arch", ["shared", "detach"])
def test_loads_mlp_models_saved_by_version_0_1(tmp_path, arch):
    # 0.1's MLP "shared"/"detach" were SB3's shared-extractor layout with one joint clipping norm
    model = PPG("MlpPolicy", cartpole(), arch="shared_extractor", clip_per_network=False, **SMALL)
    model.learn(128)
    model.save(tmp_path / "old.zip")
    _as_saved_by_version_0_1(tmp_path / "old.zip", arch)
    with pytest.warns(UserWarning, match="saved by sb3-pgx 0.1"):
        loaded = PPG.load(tmp_path / "old.zip", env=cartpole())
    assert loaded.arch == "shared_extractor" and loaded.clip_per_network is False
    obs = model.env.observation_space.sample()[None]
    assert np.array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    loaded.learn(128, reset_num_timesteps=False)


def test_models_saved_by_this_version_load_without_overrides(tmp_path):
    model = PPG("MlpPolicy", cartpole(), arch="shared", **SMALL)
    model.save(tmp_path / "new.zip")
    loaded = PPG.load(tmp_path / "new.zip")
    assert loaded.arch == "shared" and loaded.clip_per_network is True


def test_non_finite_loss_skips_the_step():
    model = PPG("MlpPolicy", cartpole(), n_policy_iterations=1, n_aux_epochs=1, **SMALL)
    model.learn(128)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.rollout_buffer.returns[:] = np.nan
    model.aux_buffer.add(model.rollout_buffer)
    with pytest.warns(UserWarning, match="non-finite"):
        model._train_aux_phase()
    for old, new in zip(before, model.policy.parameters()):
        assert th.equal(old, new)
