"""What every method gives the training loop, and the off-policy machinery they share.

A method owns its networks, its collection policy (with exploration), its greedy
evaluation policy, and :meth:`update`, one gradient step on a replay sample.
"""
from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch.profiler import record_function
from torchrl.data import ReplayBuffer
from torchrl.envs import EnvBase
from torchrl.modules import EGreedyModule
from torchrl.objectives import HardUpdate, SoftUpdate, ValueEstimators

from uavmarl.models.precision import Autocast, autocast


def expand_done_to_agents(td: TensorDictBase) -> TensorDictBase:
    """Copy the root ``("next", done|terminated|truncated) [..., 1]`` to ``("next", "agents", k) [..., M, 1]``,
    the per-agent keys TorchRL's losses read beside the per-agent reward. Used as collector ``postproc``."""
    shape = td.get(("next", "agents", "reward")).shape
    for key in ("done", "terminated", "truncated"):
        td.set(("next", "agents", key), td.get(("next", key)).unsqueeze(-1).expand(shape))
    return td


def n_step_transitions(batch: TensorDictBase, n: int, gamma: float, reward_key) -> TensorDictBase:
    """``batch [E, T]`` (rows of whole episodes, each ending in ``done``) with each transition's
    ``next`` replaced by the state ``n`` steps on and its reward by ``r_t + γ r_{t+1} + ... + γ^{n-1}
    r_{t+n-1}`` (docs/model.md "Choices where the paper is silent or differs"); a window that meets the episode's end stops there, with that
    end's ``done``, so the target bootstraps only after exactly ``n`` rewards, at ``γ^n``."""
    E, T = batch.shape
    nxt = batch.get("next")
    done = nxt.get("done").reshape(E, T)
    if not bool(done[:, -1].all()):
        raise ValueError("n-step targets need rows of whole episodes: every row must end with done")
    t = torch.arange(T, device=done.device).expand(E, T)
    reward = batch.get(reward_key)  # a ("next", ...) key
    total, last, open_ = reward.clone(), t, ~done  # open_: the window from t runs past step t + k - 1
    for k in range(1, n):
        j = (t + k).clamp(max=T - 1)
        step = open_ & (t + k < T)
        r = reward.gather(1, j.reshape(E, T, *([1] * (reward.dim() - 2))).expand_as(reward))
        total = total + gamma**k * r * step.reshape(E, T, *([1] * (reward.dim() - 2)))
        last = torch.where(step, j, last)
        open_ = step & ~done.gather(1, j)
    shifted = nxt[torch.arange(E, device=done.device).unsqueeze(-1), last]
    shifted.set(reward_key[1:], total)
    out = batch.clone(False)
    out.set("next", shifted)
    return out


class Method:
    """A method with no learning; subclasses set the networks and :meth:`update`."""

    learns = False

    def __init__(self, cfg, env: EnvBase, *, total_frames: int | None, episodes_per_batch: int, updates_per_batch: int,
                 compile: bool = False, precision: str = "fp32"):
        self.cfg, self.env, self.compile, self.precision = cfg, env, compile, precision
        self._made = dict(total_frames=total_frames, episodes_per_batch=episodes_per_batch, updates_per_batch=updates_per_batch,
                          precision=precision)  # what a fresh copy of the networks is built with (OffPolicyMethod.reset_networks)
        # the run's schedule: epsilon anneals over total_frames (None: a run with a time budget alone);
        # a hard target copy every target_update_episodes is a number of gradient steps through the other two
        self.total_frames, self.episodes_per_batch, self.updates_per_batch = total_frames, episodes_per_batch, updates_per_batch
        self.n_agents = env.n_agents
        self.n_actions = env.full_action_spec_unbatched["agents", "action"].space.n
        self.obs_dim = env.observation_spec["agents", "observation"].shape[-1]
        self.collect_policy: TensorDictModule | None = None  # None: uniform random actions
        self.eval_policy: TensorDictModule | None = None
        self.exploration: EGreedyModule | None = None
        self.actor_net: torch.nn.Module | None = None  # the logits net of an actor-critic: obs [*B, M, D] -> [*B, M, A]

    @property
    def epsilon(self) -> float:
        return float(self.exploration.eps) if self.exploration is not None else float("nan")

    def after_batch(self, frames: int, time_done: float = 0.0) -> None:
        """Anneal exploration by ``frames`` env steps; ``time_done``: the share of the run's time
        budget spent (0 without one), for the schedules that follow whichever budget ends the run."""

    def in_precision(self, policy: TensorDictModule) -> TensorDictModule:
        """``policy`` run in the method's precision (:mod:`uavmarl.models.precision`)."""
        return policy if self.precision == "fp32" else Autocast(policy, self.precision, self.env.device)

    def learn(self, batch: TensorDictBase, buffer: ReplayBuffer, *, warm: bool) -> dict[str, float]:
        """What the loop calls with each collected ``batch`` ``[E, T]`` (the collect hook): learn
        from it, with the run's replay ``buffer`` (checkpointed with the run) at hand, and return
        the loss terms averaged over its gradient steps (empty: no step). ``warm``: past
        ``trainer.warmup_episodes``. An on-policy method overrides this to update on ``batch``
        itself; the off-policy ones store it and sample (:class:`OffPolicyMethod`)."""
        return {}

    def update(self, sample: TensorDictBase) -> dict[str, float]:
        """One gradient step on ``sample`` (the update hook); the loss terms."""
        return {}

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass

    def load_weights(self, state: dict) -> None:
        """From a :meth:`state_dict`, what acting needs: the networks, not the optimiser or the
        schedules (so that a checkpoint of an older optimiser layout still evaluates)."""
        self.load_state_dict(state)


class OffPolicyMethod(Method):
    """Replay-based methods: a TorchRL loss, one Adam, a target updater and epsilon-greedy.

    Subclasses build ``self.loss`` and the greedy policy, then call :meth:`_finish`.
    """

    learns = True

    def transitions(self, batch: TensorDictBase) -> TensorDictBase:
        """A collector batch ``[E, T]`` as flat replay transitions ``[E * T]``: the large ``info``
        keys dropped, with ``reward: team`` every agent's reward replaced by the team's (the sum
        over agents, the return that is reported), times ``reward_scale``, and with ``n_step`` > 1
        as :func:`n_step_transitions`."""
        batch = batch.exclude("info", ("next", "info"))
        key = ("next", "agents", "reward")
        reward = batch.get(key)
        if self.cfg.reward == "team":
            reward = reward.sum(-2, keepdim=True).expand_as(reward)
        batch.set(key, reward * self.cfg.reward_scale)
        if self.cfg.n_step > 1:
            batch = n_step_transitions(batch, self.cfg.n_step, self.cfg.gamma, key)
        return batch.reshape(-1)

    def learn(self, batch: TensorDictBase, buffer: ReplayBuffer, *, warm: bool) -> dict[str, float]:
        """The batch's transitions into ``buffer``; once ``warm``, ``updates_per_batch`` steps on samples of it."""
        with record_function("buffer_extend"):
            buffer.extend(self.transitions(batch))
        if not warm:
            return {}
        losses = []
        for _ in range(self.updates_per_batch):
            with record_function("buffer_sample"):
                sample = buffer.sample()
            prioritized = "priority_weight" in sample.keys()
            if prioritized:  # one weight per transition [B], for every agent's TD term [B, M]
                sample.set("priority_weight", sample.get("priority_weight").unsqueeze(-1).expand(-1, self.n_agents))
            losses.append(self.update(sample))
            if prioritized:
                buffer.update_priority(sample.get("index"), self.priority(sample))
        return {k: sum(d[k] for d in losses) / len(losses) for k in (losses[0] if losses else {})}

    def priority(self, sample: TensorDictBase) -> torch.Tensor:
        """Each transition's replay priority ``[B]`` after :meth:`update` on ``sample``: the largest
        of its agents' ``|TD error|`` (the loss's ``td_error [B, M(, 1)]``, docs/model.md)."""
        return sample.get("td_error").reshape(sample.shape[0], -1).amax(-1)

    def after_batch(self, frames: int, time_done: float = 0.0) -> None:
        """Anneal epsilon linearly by ``frames`` env steps (one tensor write, not one per frame), over
        ``eps_anneal_fraction`` of the run's frames or of its time budget, whichever is further on."""
        self.frames += frames
        cfg = self.cfg
        done = min(1.0, max(self.frames / self.anneal_frames, time_done / cfg.eps_anneal_fraction))
        self.exploration.eps.fill_(cfg.eps_init + (cfg.eps_end - cfg.eps_init) * done)

    def _finish(self, greedy: TensorDictModule, param_groups: list[dict], *, targets: bool = True) -> None:
        cfg, env = self.cfg, self.env
        self.frames = self.updates = 0
        self.anneal_frames = math.inf if self.total_frames is None else max(1, int(cfg.eps_anneal_fraction * self.total_frames))
        # EGreedyModule's own annealing is never stepped: after_batch sets eps
        self.exploration = EGreedyModule(env.full_action_spec_unbatched, eps_init=cfg.eps_init, eps_end=cfg.eps_end,
                                         annealing_num_steps=1, action_key=env.action_key)
        self.eval_policy = self.in_precision(greedy)
        self.collect_policy = self.in_precision(TensorDictSequential(greedy, self.exploration))
        self.group_names = [g.pop("name") for g in param_groups]
        self.param_groups = [g["params"] for g in param_groups]
        self.optimizer = torch.optim.Adam(param_groups)
        # trainer.compile: the loss's forward and backward through torch.compile (same values as eager)
        self.loss_fn = torch.compile(self.loss) if self.compile else self.loss
        # the TD target bootstraps after n_step rewards (a window cut by the episode's end does not bootstrap)
        self.loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma ** cfg.n_step)
        if not targets:  # the loss bootstraps from its own critic (CrossQ)
            self.target_updater = None
        elif cfg.target_update == "hard":
            # the paper copies the targets every `target_update_episodes` episodes
            interval = max(1, math.ceil(cfg.target_update_episodes / self.episodes_per_batch * self.updates_per_batch))
            # TorchRL's HardUpdate copies on the step after its counter reaches the interval,
            # i.e. every interval + 1 steps: pass interval - 1 to copy every `interval` updates
            self.target_updater = HardUpdate(self.loss, value_network_update_interval=interval - 1)
        else:
            self.target_updater = SoftUpdate(self.loss, tau=cfg.tau)

    def update(self, sample: TensorDictBase) -> dict[str, float]:
        """One gradient step on ``sample``; the loss terms and per-network gradient norms.
        The labelled sections show up in ``torch.profiler`` traces (scripts/bench.py profile)."""
        with record_function("loss_forward"), autocast(self.precision, self.env.device):
            out = self.loss_fn(sample)
            total = sum(v for k, v in out.items() if k.startswith("loss"))
        with record_function("backward"):
            self.optimizer.zero_grad(set_to_none=True)
            total.backward()
        with record_function("optimizer"):
            # each network (actor, critic, temperature) clipped on its own: one shared norm lets the
            # critic's large TD gradients shrink the actor's step
            norms = [torch.nn.utils.clip_grad_norm_(p, self.cfg.max_grad_norm) for p in self.param_groups]
            self.optimizer.step()
        if self.target_updater is not None:
            with record_function("target_update"):
                self.target_updater.step()
        self.updates += 1
        if self.cfg.reset_every and self.updates % self.cfg.reset_every == 0:
            self.reset_networks()
        metrics = {k: float(v.detach()) for k, v in out.items() if v.numel() == 1}
        metrics.update({f"grad_norm_{name}": float(n) for name, n in zip(self.group_names, norms)})
        return metrics

    def reset_networks(self) -> None:
        """Every network of the loss (actors, critics, their targets) back to a fresh draw of its
        initialisation and its Adam moments cleared: the periodic resets of SR-SAC (D'Oro et al.,
        ICLR 2023), every ``method.reset_every`` updates. The replay buffer, the temperature and the
        schedules stay."""
        fresh = type(self)(self.cfg, self.env, **self._made).loss.state_dict()
        self.loss.load_state_dict({k: v for k, v in fresh.items() if "alpha" not in k}, strict=False)
        for name, params in zip(self.group_names, self.param_groups):
            if name != "alpha":
                for p in params:
                    self.optimizer.state.pop(p, None)

    def state_dict(self) -> dict:
        return {
            "updates": self.updates,  # the reset schedule
            "loss": self.loss.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "exploration": self.exploration.state_dict(),
            "target_update_counter": getattr(self.target_updater, "counter", 0),  # hard-update schedule
            "frames": self.frames,
        }

    def load_weights(self, state: dict) -> None:
        self.loss.load_state_dict(state["loss"])

    def load_state_dict(self, state: dict) -> None:
        self.loss.load_state_dict(state["loss"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.exploration.load_state_dict(state["exploration"])
        self.frames, self.updates = int(state.get("frames", 0)), int(state.get("updates", 0))
        if hasattr(self.target_updater, "counter"):
            self.target_updater.counter = int(state.get("target_update_counter", 0))
