"""What a trained policy does, and what its value network believes, from a run's checkpoint.

    python scripts/diagnose.py outputs/2026-12-16/19-00-00 [--worlds 100] [--seed 777]

Greedy episodes in ``--worlds`` fresh worlds: return and support rate; per agent the action
histogram (0 hover, 1 +x, 2 -x, 3 +y, 4 -y, 5 up, 6 down), mean altitude, mean and spread of the
final position, the number of distinct final positions over the worlds (1: the policy ignores
the world and flies one fixed route) and the agent's return. For the learners, the value
network on the visited states: the spread of Q over states and over actions, how often its
argmax agrees with the greedy action, Q of the action taken against the discounted return
observed from that step (in reward units, ``reward_scale`` undone), and for the actor-critics
the return of acting greedily on the critic itself (``a_m = argmax Q_m(s, .)``, centralised,
in the same worlds): above the actor's, the actor is what falls short; near it, the critic.
"""
from __future__ import annotations

import argparse

import torch

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.metrics import episode_values
from uavmarl.envs.rollout import greedy_episodes
from uavmarl.notices import one_line_errors, one_line_warnings
from uavmarl.training.factory import load_trained

one_line_warnings()


def action_values(method, td):
    """``[E, T, M, 7]`` Q of the method's value network (the first critic of SAC's twins)."""
    loss, td = method.loss, td.clone()
    if getattr(method, "hears", False):  # the heard critic reads what each actor hears
        method.add_messages(td)
    if hasattr(loss, "qvalue_network"):
        with loss.qvalue_network_params[0].to_module(loss.qvalue_network):
            return loss.qvalue_network(td)["agents", "action_value"]
    return method.eval_policy(td)["agents", "action_value"]


def discounted(reward: torch.Tensor, gamma: float) -> torch.Tensor:
    """Returns-to-go ``G_t = sum_k gamma^k r_{t+k}`` along dim 1 of ``reward [E, T, M]``."""
    out, running = torch.zeros_like(reward), torch.zeros_like(reward[:, 0])
    for t in range(reward.shape[1] - 1, -1, -1):
        running = reward[:, t] + gamma * running
        out[:, t] = running
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a run directory or checkpoint file")
    ap.add_argument("--worlds", type=int, default=100)
    ap.add_argument("--seed", type=int, default=777)
    args = ap.parse_args()
    with one_line_errors("diagnose"):
        cfg, method, _ = load_trained(args.run)
    env = UAVBSEnv(cfg.env, num_envs=args.worlds, seed=args.seed)
    ro = greedy_episodes(env, method.eval_policy)
    v, M = episode_values(ro, env.n_agents), env.n_agents
    print(f"{cfg.method.name}: return {v['return'].mean():.1f}, support rate {v['support_rate'].mean():.3f}, "
          f"overlap {v['overlap'].mean():.3f}, UEs served by agents {v['served_by_agents'].mean():.1f}")
    act, pos = ro["agents", "action"], ro["next", "info", "uav_pos"][..., :M, :]
    for m in range(M):
        hist = torch.bincount(act[..., m].flatten(), minlength=7).float()
        final = pos[:, -1, m, :2]
        print(f"  agent {m}: actions {[round(x, 2) for x in (hist / hist.sum()).tolist()]}, mean altitude "
              f"{pos[..., m, 2].mean():.0f} m, final xy {final.mean(0).round().tolist()} ± {final.std(0).round().tolist()}, "
              f"{len({tuple(p) for p in final.tolist()})} distinct final positions, return {v['return_agent'][:, m].mean():.1f}")
    if not method.learns:
        return
    with torch.no_grad():
        q = action_values(method, ro) / cfg.method.reward_scale  # [E, T, M, 7]
    reward = ro["next", "agents", "reward"].squeeze(-1)
    if cfg.method.reward == "team":
        reward = reward.sum(-1, keepdim=True).expand_as(reward)
    taken = q.gather(-1, act.unsqueeze(-1)).squeeze(-1)
    observed = discounted(reward, cfg.method.gamma)
    print(f"  Q spread over states {q.std((0, 1)).mean():.2f}, over actions {q.std(-1).mean():.2f} (reward units); "
          f"argmax Q = greedy action {(q.argmax(-1) == act).float().mean():.2f} of steps")
    for t in (0, env.cfg.episode_steps // 2, env.cfg.episode_steps - 1):
        print(f"  t={t:2d}: Q(s, a_taken) {taken[:, t].mean():8.1f}  discounted return observed {observed[:, t].mean():8.1f}")
    if hasattr(method.loss, "qvalue_network"):
        def critic_greedy(td):
            return td.set(env.action_key, action_values(method, td).argmax(-1))
        env.set_seed(args.seed)  # the same worlds
        ro_q = greedy_episodes(env, critic_greedy)
        vq = episode_values(ro_q, M)
        print(f"  greedy on the critic (centralised): return {vq['return'].mean():.1f}, "
              f"support rate {vq['support_rate'].mean():.3f}")


if __name__ == "__main__":
    main()
