"""The learners' targets by hand, greedy evaluation without exploration, the planner's optimality
against single-agent deviations, and a learning smoke test on a tiny world.

TD targets: with every weight zero and chosen output biases, each network's output is a known
constant, so the loss a TorchRL loss module computes on a hand-built batch can be written down
from model-free arithmetic (uniform policy, ``max`` / ``min`` over known numbers).
"""
from __future__ import annotations

import math

import pytest
import torch
from hydra import compose, initialize_config_dir
from repo import REPO
from tensordict import TensorDict
from torchrl.envs.utils import ExplorationType, set_exploration_type

from uavmarl.envs import UAVBSEnv
from uavmarl.methods import build_method, expand_done_to_agents
from uavmarl.methods.reference import PlannerNet
from uavmarl.training import train
from uavmarl.training.loop import evaluate

A = 7
# the hand-computed loss tests set the critic's outputs through its output biases (set_critic_output), on the
# shipped critic (dueling, its advantage reading what each actor reads) and on the one-trunk shared critic
CRITICS = ["dueling-own", "dueling-actor", "shared"]  # trunk-advantage
SMALL_ENV = ["env.n_ues=5", "env.n_agents=2", "env.n_nonagents=1", "env.episode_steps=4"]


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*SMALL_ENV, "trainer.num_threads=1", *overrides])


def make_method(*overrides: str, num_envs: int = 4):
    cfg = compose_cfg(*overrides)
    env = UAVBSEnv(cfg.env, num_envs=num_envs, seed=0)
    return cfg, env, build_method(cfg.method, env, total_frames=1000, episodes_per_batch=num_envs, updates_per_batch=1)


def set_constant_output(params, bias: torch.Tensor) -> None:
    """Zero every weight and bias, then set the output layers' biases (those whose last dim is
    ``bias.shape[-1]``: one, or the leader's and the followers') so the network outputs ``bias``
    whatever its input."""
    outputs = []
    for key, p in params.items(True, True):
        p.data.zero_()
        if key[-1].endswith("bias") and p.shape[-1] == bias.shape[-1]:
            outputs.append(p)
    assert outputs
    for p in outputs:
        p.data.copy_(bias.expand_as(p))


def critic_overrides(trunk: str) -> list[str]:
    """``"dueling-actor"`` -> the overrides of that critic (trunk, and for dueling its advantage)."""
    name, _, advantage = trunk.partition("-")
    return [f"method.critic.trunk={name}"] + ([f"method.critic.advantage={advantage}"] if advantage else [])


def set_critic_output(params, q: torch.Tensor, trunk: str, n_agents: int) -> None:
    """Make the critic output ``q [K, M·7]`` (``K`` twin copies) whatever its input, with every weight zero.

    ``shared``: the output biases are ``q``. ``dueling-own`` / ``dueling-actor`` (``Q_m = V_m + A_m -
    mean A_m``): the value head's bias is ``mean_a q_m``, and the advantage heads' (the own-observation
    MLPs of every agent, or of the followers with the leader's centralised trunk) are
    ``q_m - mean_a q_m + c_m`` with an offset ``c_m`` that the centring must remove."""
    if trunk.startswith("shared"):
        return set_constant_output(params, q)
    K, M = q.shape[0], n_agents
    q = q.view(K, M, A)
    value, adv = q.mean(-1), q - q.mean(-1, keepdim=True) + torch.arange(1.0, M + 1).view(1, M, 1)
    found = set()
    for key, p in params.items(True, True):
        p.data.zero_()
        part = key[1]  # ("module", part, ...)
        if key[-1].endswith("bias") and part == "value" and p.shape[-1] == M:  # V's output layer: [K, M]
            p.data.copy_(value)
        elif key[-1].endswith("bias") and part == "advantage" and p.shape[-1] == A:  # own-observation A: the first agents
            p.data.copy_(adv[:, :p.shape[-2]])
        elif key[-1].endswith("bias") and part == "central" and p.shape[-1] == A:  # the leader's A over all rows
            p.data.copy_(adv[:, -1])
        else:
            continue
        found.add(part)
    assert found == ({"value", "advantage", "central"} if trunk == "dueling-actor" else {"value", "advantage"}), found


def hand_batch(env, B: int, reward, terminated, action):
    """A replay batch ``[B]`` with the per-agent keys the collector's postproc writes."""
    M, D = env.n_agents, env.observation_spec["agents", "observation"].shape[-1]
    g = torch.Generator().manual_seed(1)
    done = terminated.clone()
    agents = lambda **kw: TensorDict(kw, batch_size=(B, M))  # noqa: E731
    return TensorDict({
        "agents": agents(observation=torch.rand(B, M, D, generator=g), action=action),
        "next": TensorDict({
            "agents": agents(observation=torch.rand(B, M, D, generator=g), reward=reward, done=done, terminated=terminated),
            "done": done[:, :1], "terminated": terminated[:, :1],
        }, batch_size=(B,)),
    }, batch_size=(B,))


# reward [B=3, M=2, 1]; the middle transition is the episode's last (terminated for both agents)
REWARD = torch.tensor([[[1.0], [2.0]], [[0.5], [-1.0]], [[3.0], [0.0]]])
TERMINATED = torch.tensor([[[False], [False]], [[True], [True]], [[False], [False]]])
ACTION = torch.tensor([[0, 6], [3, 1], [5, 5]])


@pytest.mark.parametrize("trunk", CRITICS)
@pytest.mark.parametrize("value_target", ["actor", "boltzmann"])
def test_sac_td_target_by_hand(value_target, trunk):
    """Discrete SAC: target = r + gamma (1 - terminated) V(s'), with ``actor``
    V = sum_a pi(a) (min_k Qt_k(a) - alpha log pi(a)) and ``boltzmann`` V = alpha logsumexp(min_k Qt_k / alpha)."""
    _cfg, env, method = make_method("method=proposed", "method.gamma=0.9", "method.alpha_init=0.5",
                                    f"method.value_target={value_target}", *critic_overrides(trunk))
    loss, M = method.loss, env.n_agents
    online = torch.tensor([[float(i) for i in range(M * A)], [float(2 * i) - 3 for i in range(M * A)]])  # [K=2, M*A]
    target = torch.tensor([[10.0 - i for i in range(M * A)], [float(i % 5) for i in range(M * A)]])
    set_constant_output(loss.actor_network_params, torch.zeros(A))  # uniform policy: log pi = -ln 7
    set_critic_output(loss.qvalue_network_params, online, trunk, M)
    set_critic_output(loss.target_qvalue_network_params, target, trunk, M)
    batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    out = loss(batch)

    alpha, gamma = 0.5, 0.9
    want = 0.0
    for b in range(3):
        for m in range(M):
            min_t = [min(target[0, m * A + a], target[1, m * A + a]).item() for a in range(A)]
            if value_target == "actor":  # uniform pi: log pi = -ln 7
                v_next = sum(min_t) / A + alpha * math.log(A)
            else:
                v_next = alpha * math.log(sum(math.exp(v / alpha) for v in min_t))
            y = REWARD[b, m, 0] + gamma * (1.0 - float(TERMINATED[b, m, 0])) * v_next
            want += sum((online[k, m * A + ACTION[b, m]] - y) ** 2 for k in range(2))
    want /= 3 * M
    assert out["loss_qvalue"].item() == pytest.approx(float(want), rel=1e-5)
    assert out["alpha"].item() == pytest.approx(alpha, rel=1e-6)
    assert out["entropy"].item() == pytest.approx(math.log(A), rel=1e-5)


@pytest.mark.parametrize("trunk", CRITICS)
@pytest.mark.parametrize("objective", ["sac", "kl"])
def test_actor_loss_by_hand(objective, trunk):
    """The actor term on constant networks: ``sac`` is sum_a pi(a) (alpha log pi(a) - min_k Q_k(a));
    ``kl`` is the cross-entropy -sum_a softmax(min_k Q_k / alpha)(a) log pi(a), whose gradient in
    the logits is pi - softmax(min_k Q_k / alpha)."""
    cfg, env, method = make_method("method=proposed", f"method.actor_loss={objective}", "method.alpha_init=0.5", *critic_overrides(trunk))
    loss, M, alpha = method.loss, env.n_agents, 0.5
    logits = torch.tensor([0.0, 1.0, -1.0, 2.0, 0.5, 0.0, -2.0])
    q = torch.tensor([[float(i % 4) for i in range(M * A)], [3.0 - 0.5 * i for i in range(M * A)]])  # [K=2, M*A]
    set_constant_output(loss.actor_network_params, logits)
    set_critic_output(loss.qvalue_network_params, q, trunk, M)
    out = loss(hand_batch(env, 3, REWARD, TERMINATED, ACTION))
    log_pi = [logits[a].item() - math.log(sum(math.exp(x) for x in logits.tolist())) for a in range(A)]
    want = 0.0
    for m in range(M):
        min_q = [min(q[0, m * A + a].item(), q[1, m * A + a].item()) for a in range(A)]
        if objective == "sac":
            want += sum(math.exp(log_pi[a]) * (alpha * log_pi[a] - min_q[a]) for a in range(A))
        else:
            z = sum(math.exp(v / alpha) for v in min_q)
            want -= sum(math.exp(min_q[a] / alpha) / z * log_pi[a] for a in range(A))
    assert out["loss_actor"].item() == pytest.approx(want / M, rel=1e-5)
    if objective == "kl":  # its gradient in each agent's output bias (= its logits): (pi - target_m) / M
        out["loss_actor"].backward()
        biases = {k[3]: p for k, p in loss.actor_network_params.items(True, True)
                  if k[-1] == "bias" and p.shape[-1] == A}  # followers: agent 0; leader: agent 1
        min_q = torch.minimum(q[0], q[1]).view(M, A)
        want_grad = (torch.softmax(logits, -1) - torch.softmax(min_q / alpha, -1)) / M
        torch.testing.assert_close(biases["followers"].grad[0], want_grad[0])
        torch.testing.assert_close(biases["leader"].grad[0], want_grad[1])


def test_joint_action_critic_target_takes_the_next_actions_from_the_actor():
    """With ``critic.trunk: joint_action`` the critic and actor terms read the replay's joint action
    and the TD target the current actors' action at the next state (here deterministic: 4)."""
    _cfg, env, method = make_method("method=proposed", "method.critic.trunk=joint_action")
    loss = method.loss
    set_constant_output(loss.actor_network_params, torch.tensor([0.0, 0, 0, 0, 60.0, 0, 0]))  # pi(4) = 1
    seen, call = [], loss._vmap_qnetworkN0
    def spy(td, params):
        seen.append(td.get(("agents", "action")).clone())
        return call(td, params)
    loss._vmap_qnetworkN0 = spy
    loss(hand_batch(env, 3, REWARD, TERMINATED, ACTION))
    assert len(seen) == 2  # target (next state), then the one critic pass on s (critic and actor terms)
    assert (seen[0] == 4).all()
    assert torch.equal(seen[1], ACTION)


@pytest.mark.parametrize("trunk", CRITICS + ["joint_action"])
def test_one_critic_pass_gives_torchrls_losses_and_gradients(trunk):
    """The loss's forward (the critic run once on s) against TorchRL's ``DiscreteSACLoss.forward``
    (critic and actor terms each running it) on the same trained-looking random networks: the same
    four numbers and the same gradient in every parameter; and it runs the critic twice, not three
    times (the target's pass on s' and one on s)."""
    from torchrl.objectives import DiscreteSACLoss
    overrides = [f"method.critic.trunk={trunk}"] if trunk == "joint_action" else critic_overrides(trunk)
    torch.manual_seed(0)
    _cfg, env, method = make_method("method=proposed", "method.alpha_init=0.3", *overrides)
    loss = method.loss
    for p in loss.parameters():
        p.data.normal_(0.0, 0.3)
    batch = hand_batch(env, 5, REWARD.repeat(2, 1, 1)[:5], TERMINATED.repeat(2, 1, 1)[:5], ACTION.repeat(2, 1)[:5])

    def run(forward):
        loss.zero_grad()
        calls = []
        real = loss._vmap_qnetworkN0
        loss._vmap_qnetworkN0 = lambda td, params: calls.append(1) or real(td, params)
        torch.manual_seed(1)  # the joint-action target draws next actions
        try:
            out = forward(loss, batch.clone())
        finally:
            loss._vmap_qnetworkN0 = real
        (out["loss_actor"] + out["loss_qvalue"] + out["loss_alpha"]).backward()
        return out, {k: p.grad.clone() for k, p in loss.named_parameters() if p.grad is not None}, len(calls)

    ours, ours_grad, ours_calls = run(type(loss).forward)
    theirs, theirs_grad, theirs_calls = run(DiscreteSACLoss.forward)
    assert (ours_calls, theirs_calls) == (2, 3)
    for key in ("loss_actor", "loss_qvalue", "loss_alpha", "alpha", "entropy"):
        torch.testing.assert_close(ours[key], theirs[key], rtol=1e-6, atol=1e-7, msg=key)
    assert ours_grad.keys() == theirs_grad.keys() and len(ours_grad) > 4
    for k in ours_grad:
        torch.testing.assert_close(ours_grad[k], theirs_grad[k], rtol=1e-5, atol=1e-7, msg=k)


def test_loss_rejects_unknown_objective():
    with pytest.raises(ValueError, match="method.actor_loss"):
        make_method("method=proposed", "method.actor_loss=reinforce")
    with pytest.raises(ValueError, match="method.value_target"):
        make_method("method=proposed", "method.value_target=max")


@pytest.mark.parametrize("double", [False, True])
def test_dqn_td_target_by_hand(double):
    """Independent Q-learning: target = r + gamma (1 - terminated) max_a Qt_m(a); double DQN:
    r + gamma (1 - terminated) Qt_m(argmax_a Q_m(a)), the online network choosing, the target valuing."""
    cfg, env, method = make_method("method=comp1", "method.gamma=0.7", "method.dueling=false",
                                     f"method.double_dqn={str(double).lower()}")
    loss, M = method.loss, env.n_agents
    online = torch.tensor([[0.0, 1, 2, 3, 4, 5, 6], [-1.0, 4, 0, 2, 2, 7, 1]])  # [M, A]
    target = torch.tensor([[3.0, 1, 9, 0, 0, 0, 2], [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.25]])
    set_constant_output(loss.value_network_params, online)
    set_constant_output(loss.target_value_network_params, target)
    out = loss(hand_batch(env, 3, REWARD, TERMINATED, ACTION))
    want = 0.0
    for b in range(3):
        for m in range(M):
            next_value = target[m, online[m].argmax()] if double else target[m].max()  # agent 0: 2 against 9
            y = REWARD[b, m, 0] + 0.7 * (1.0 - float(TERMINATED[b, m, 0])) * next_value
            want += (online[m, ACTION[b, m]] - y) ** 2
    assert out["loss"].item() == pytest.approx(float(want) / (3 * M), rel=1e-5)


def test_dueling_dqn_td_target_by_hand():
    """A dueling Q-network: each agent's network outputs ``[V, A_1..A_7]`` and
    ``Q(a) = V + A_a - mean A``; the TD loss on those Q-values, by hand, for online and target."""
    cfg, env, method = make_method("method=comp1", "method.gamma=0.7", "method.dueling=true")
    loss, M = method.loss, env.n_agents
    online = torch.tensor([[2.0, 0, 1, 2, 3, 4, 5, 6], [-3.0, -1, 4, 0, 2, 2, 7, 1]])  # [M, 1 + A]: V, then A
    target = torch.tensor([[0.5, 3, 1, 9, 0, 0, 0, 2], [1.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.25]])
    set_constant_output(loss.value_network_params, online)
    set_constant_output(loss.target_value_network_params, target)

    def q(raw, m, a):  # V + A_a - mean A, in plain Python
        adv = [float(x) for x in raw[m, 1:]]
        return float(raw[m, 0]) + adv[a] - sum(adv) / len(adv)

    out = loss(hand_batch(env, 3, REWARD, TERMINATED, ACTION))
    want = 0.0
    for b in range(3):
        for m in range(M):
            y = REWARD[b, m, 0] + 0.7 * (1.0 - float(TERMINATED[b, m, 0])) * max(q(target, m, a) for a in range(7))
            want += (q(online, m, int(ACTION[b, m])) - y) ** 2
    assert out["loss"].item() == pytest.approx(float(want) / (3 * M), rel=1e-5)
    td = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    values = method.eval_policy(td)["agents", "action_value"]  # [3, M, 7], the greedy policy's Q-values
    assert torch.allclose(values.mean(-1), online[:, 0].expand(3, M), atol=1e-5)  # the mean of Q is V


@pytest.mark.parametrize("reward,scale", [("team", 0.1), ("individual", 2.0)])
def test_transitions_team_or_individual_reward(reward, scale):
    cfg, env, method = make_method("method=proposed", f"method.reward={reward}", f"method.reward_scale={scale}", num_envs=2)
    batch = env.rollout(3, break_when_any_done=False)  # [E=2, T=3], random actions
    r = batch["next", "agents", "reward"]  # [2, 3, M, 1]
    flat = method.transitions(batch)
    assert flat.batch_size == torch.Size([6]) and "info" not in flat.keys() and ("next", "info") not in flat.keys(True)
    got = flat["next", "agents", "reward"].view(2, 3, env.n_agents)
    for e in range(2):
        for t in range(3):
            for m in range(env.n_agents):
                want = sum(r[e, t, k, 0] for k in range(env.n_agents)) if reward == "team" else r[e, t, m, 0]
                assert got[e, t, m].item() == pytest.approx(scale * float(want), rel=1e-5)


def test_n_step_transitions_by_hand():
    """Rewards 0, 2, 4, 6, 8 (agent 0) with γ = 0.5 and n = 3: the target's reward is r_t + r_t+1 / 2 + r_t+2 / 4,
    its next state three steps on; a window that meets a done stops there, with that done."""
    from uavmarl.methods.base import n_step_transitions

    E, T, M = 2, 5, 2
    r = torch.arange(E * T * M, dtype=torch.float32).reshape(E, T, M, 1)
    done = torch.zeros(E, T, 1, dtype=torch.bool)
    done[:, -1] = done[1, 1] = True  # row 1 holds two episodes, of 2 and 3 steps
    obs = torch.arange(E * T, dtype=torch.float32).reshape(E, T, 1)
    nxt = TensorDict({"obs": obs + 100, "done": done, "agents": TensorDict({"reward": r}, batch_size=(E, T, M))}, batch_size=(E, T))
    batch = TensorDict({"obs": obs, "next": nxt}, batch_size=(E, T))
    out = n_step_transitions(batch, 3, 0.5, ("next", "agents", "reward"))
    assert out["next", "agents", "reward"][..., 0, 0].tolist() == [[0 + 1 + 1, 2 + 2 + 1.5, 4 + 3 + 2, 6 + 4, 8],
                                                                    [10 + 6, 12, 14 + 8 + 4.5, 16 + 9, 18]]
    assert out["next", "obs"].squeeze(-1).tolist() == [[102, 103, 104, 104, 104], [106, 106, 109, 109, 109]]
    assert out["next", "done"].squeeze(-1).tolist() == [[False, False, True, True, True], [True] * 5]
    assert torch.equal(out["obs"], obs)  # the state a transition starts from is its own
    assert torch.equal(n_step_transitions(batch, 1, 0.5, ("next", "agents", "reward"))["next", "obs"], obs + 100)
    done[0, -1] = False
    with pytest.raises(ValueError, match="whole episodes"):
        n_step_transitions(batch, 3, 0.5, ("next", "agents", "reward"))


@pytest.mark.parametrize("method_name", ["proposed", "comp1"])
def test_n_step_targets_bootstrap_at_gamma_to_the_n(method_name):
    cfg, env, method = make_method(f"method={method_name}", "method.gamma=0.7", "method.n_step=3", "method.reward=individual",
                                   "method.reward_scale=1.0", num_envs=2)
    assert float(method.loss.value_estimator.gamma) == pytest.approx(0.7**3)
    batch = expand_done_to_agents(env.rollout(4, break_when_any_done=False))  # one whole episode of 4 steps per world
    flat = method.transitions(batch).view(2, 4)
    r = batch["next", "agents", "reward"]
    assert torch.allclose(flat["next", "agents", "reward"][:, 0], r[:, 0] + 0.7 * r[:, 1] + 0.49 * r[:, 2])
    assert torch.equal(flat["next", "agents", "observation"][:, 0], batch["next", "agents", "observation"][:, 2])
    assert flat["next", "agents", "done"][:, 1:].all() and not flat["next", "agents", "done"][:, 0].any()


@pytest.mark.parametrize("method_name", ["proposed", "comp2", "comp1"])
def test_greedy_policy_ignores_epsilon(method_name):
    cfg, env, method = make_method(f"method={method_name}", num_envs=64)
    method.exploration.eps.fill_(1.0)  # every collected action random
    td = env.reset()
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        greedy = method.eval_policy(td.clone())["agents", "action"]
        method.exploration.eps.fill_(0.0)  # the greedy policy does not read epsilon
        without_exploration = method.eval_policy(td.clone())["agents", "action"]
    out = method.eval_policy(td.clone())
    scores = out["agents", "logits"] if ("agents", "logits") in out.keys(True) else out["agents", "action_value"]
    assert torch.equal(greedy, without_exploration) and torch.equal(greedy, scores.argmax(-1))
    assert len(set(greedy.flatten().tolist())) > 1  # not one constant action: argmax of real scores
    method.exploration.eps.fill_(1.0)
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        explored = method.collect_policy(td.clone())["agents", "action"]
    assert (explored != greedy).float().mean() > 0.5  # eps = 1: about 6/7 differ


def test_planner_joint_action_beats_every_single_agent_deviation():
    env = UAVBSEnv({"n_ues": 25, "n_agents": 4}, num_envs=6, seed=3)
    td = env.rollout(5, break_when_any_done=False)[:, -1]["next"]  # a mid-episode state, agents moved apart
    info = td["info"]
    state = (info["uav_pos"], info["ue_pos"], info["ue_service"], info["energy"], info["uav_active"])
    planner = PlannerNet(env.world, max_sweeps=20)
    joint = planner(*state)
    best = planner.team_reward(*state, joint)
    assert (best > 0).all()
    for m in range(4):
        for a in range(A):
            deviation = joint.clone()
            deviation[:, m] = a
            assert (planner.team_reward(*state, deviation) <= best + 1e-4).all(), (m, a)
    # it also beats hovering in place, where hovering is not its choice
    hover = planner.team_reward(*state, torch.zeros_like(joint))
    assert (best >= hover).all() and (best > hover).any()


def test_planner_score_is_the_reward_env_step_gives():
    """In a world where nothing moves but the agents (UEs at speed 0, no non-agent failures), the
    planner's predicted team reward of its joint action is the reward ``env.step`` then pays."""
    env = UAVBSEnv({"n_ues": 25, "n_agents": 4, "ue_max_speed_kmh": 0.0, "nonagent_failure_prob": 0.0}, num_envs=6, seed=3)
    td = env.rollout(5, break_when_any_done=False)[:, -1]["next"]  # the env now stands at this state
    info = td["info"]
    state = (info["uav_pos"], info["ue_pos"], info["ue_service"], info["energy"], info["uav_active"])
    planner = PlannerNet(env.world, max_sweeps=20)
    joint = planner(*state)
    predicted = planner.team_reward(*state, joint)
    step = env.step(td.exclude("next").set(env.action_key, joint))
    paid = step["next", "agents", "reward"].sum((-2, -1))
    torch.testing.assert_close(predicted, paid, rtol=1e-5, atol=1e-4)
    assert not torch.equal(step["next", "info", "uav_pos"], info["uav_pos"])  # the agents did move
    assert torch.equal(step["next", "info", "ue_pos"], info["ue_pos"])  # and nothing else


@pytest.mark.slow
def test_learning_smoke_tiny_world(tmp_path):
    """One agent, three UEs, six-step episodes: a short Proposed run beats its untrained network
    on the same 64 fresh worlds by a margin."""
    tiny = ["env.n_agents=1", "env.n_nonagents=0", "env.n_ues=3", "env.episode_steps=6", "num_envs=16",
            "trainer.episodes=640", "trainer.updates_per_batch=16", "trainer.batch_size=128", "trainer.warmup_episodes=32",
            "trainer.eval_every=0", "trainer.checkpoint_every=40", "trainer.progress=false", "seed=0"]
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        cfg = compose("config", overrides=["trainer.num_threads=1", *tiny])
    train(cfg, tmp_path)
    eval_env = UAVBSEnv(cfg.env, num_envs=64, seed=99)
    torch.manual_seed(cfg.seed)  # train() builds its networks right after seeding the same way
    untrained = build_method(cfg.method, eval_env, total_frames=1, episodes_per_batch=16, updates_per_batch=1)
    before = evaluate(untrained, eval_env)["return"]
    untrained.load_state_dict(torch.load(tmp_path / "checkpoints" / "last.pt", weights_only=True)["method"])
    eval_env.set_seed(99)  # the same 64 worlds again
    after = evaluate(untrained, eval_env)["return"]
    assert after > before * 1.2 + 5.0, (before, after)


@pytest.mark.slow
def test_compiled_loss_equals_eager_on_the_same_batch():
    """trainer.compile: the torch.compile'd SAC loss (the costlier of the two) gives the eager
    loss's values and gradients on the same batch."""
    cfg, env, method = make_method("method=proposed", num_envs=4)
    _, _, compiled = make_method("method=proposed", num_envs=4)
    compiled.loss.load_state_dict(method.loss.state_dict())
    compiled.loss_fn = torch.compile(compiled.loss)
    batch = method.transitions(expand_done_to_agents(env.rollout(4, break_when_any_done=False)))
    eager_out, compiled_out = method.loss_fn(batch.clone()), compiled.loss_fn(batch.clone())
    for key in eager_out.keys():
        torch.testing.assert_close(compiled_out[key], eager_out[key], rtol=1e-4, atol=1e-5)
    for out in (eager_out, compiled_out):
        sum(v for k, v in out.items() if k.startswith("loss")).backward()
    grads = lambda loss: [p.grad for p in loss.parameters() if p.grad is not None]  # noqa: E731
    assert len(grads(method.loss)) == len(grads(compiled.loss)) > 0
    for a, b in zip(grads(method.loss), grads(compiled.loss)):
        torch.testing.assert_close(b, a, rtol=1e-3, atol=1e-5)
