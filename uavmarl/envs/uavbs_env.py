"""``UAVBSEnv``: the batched multi-UAV access world as a TorchRL ``EnvBase``.

Keys (``E`` envs, ``M`` agents, ``K`` non-agents, ``N`` UEs, ``D`` observation size):
``("agents","observation") [E,M,D]`` float32, ``("agents","action") [E,M]`` int64 in
``0..6``, ``("agents","reward") [E,M,1]``, ``done/terminated/truncated [E,1]`` bool and,
under ``"info"``, the world after the step (see :meth:`UAVBSEnv._info`).
"""
from __future__ import annotations

from typing import Any, Mapping

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from uavmarl.envs.config import load_env_config
from uavmarl.envs.observation import obs_dim, observe, other_uav_index
from uavmarl.envs.world import N_ACTIONS, World


class UAVBSEnv(EnvBase):
    """A batch of ``num_envs`` multi-UAV 60 GHz access worlds.

    Args:
        cfg: the ``env`` node of the composed config, or a dict with any subset of its
            keys (the rest take the defaults of ``configs/env/pomdp.yaml``), or ``None``.
        num_envs: number of worlds ``E`` stepped together.
        device: where every tensor lives; the same code runs on CPU and CUDA.
        seed: seed of the env's own generator; ``None`` draws one from torch's global RNG.

    Episodes last ``episode_steps`` steps and end with ``terminated = done = True``
    (the task has a fixed horizon and the time fraction is observed); ``truncated`` is
    always False here and is left for time-limit transforms.
    """

    batch_locked = True

    def __init__(self, cfg: Mapping[str, Any] | None = None, *, num_envs: int = 1, device: Any = "cpu", seed: int | None = None):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs <= 0:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.cfg = load_env_config(cfg)
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        self._gen = torch.Generator(device=self.device)
        self._set_seed(int(torch.randint(0, 2**62, (1,)).item()) if seed is None else seed)
        self.world = World(self.cfg, num_envs, self.device, self._gen)
        self._others = other_uav_index(self.world.M, self.world.J, self.device)
        self._make_specs()

    @property
    def n_agents(self) -> int:
        return self.world.M

    @property
    def rng_state(self) -> torch.Tensor:
        """State of the env's own generator (for checkpoints)."""
        return self._gen.get_state()

    @rng_state.setter
    def rng_state(self, state: torch.Tensor) -> None:
        self._gen.set_state(state)

    def _make_specs(self) -> None:
        E, M, J, N = self.batch_size[0], self.world.M, self.world.J, self.world.N
        d = self.device
        f = dict(device=d, dtype=torch.float32)
        flag = lambda *s: Categorical(2, shape=(E, *s), dtype=torch.bool, device=d)  # noqa: E731
        integer = lambda *s: Unbounded(shape=(E, *s), dtype=torch.int64, device=d)  # noqa: E731
        info = Composite(
            ue_pos=Unbounded(shape=(E, N, 3), **f), uav_pos=Unbounded(shape=(E, J, 3), **f),
            energy=Unbounded(shape=(E, M), **f), uav_active=flag(J),
            ue_service=Categorical(4, shape=(E, N), dtype=torch.int64, device=d), serving_uav=integer(N),
            rate_mbps=Unbounded(shape=(E, N), **f), qos=Unbounded(shape=(E, N), **f),
            support_rate=Unbounded(shape=(E, 1), **f), overlap=Unbounded(shape=(E, 1), **f), step=integer(1),
            shape=(E,), device=d,
        )
        self.observation_spec = Composite(
            agents=Composite(observation=Unbounded(shape=(E, M, obs_dim(self.cfg)), **f), shape=(E, M), device=d),
            info=info, shape=(E,), device=d,
        )
        self.action_spec = Composite(
            agents=Composite(action=Categorical(N_ACTIONS, shape=(E, M), dtype=torch.int64, device=d), shape=(E, M), device=d),
            shape=(E,), device=d,
        )
        self.reward_spec = Composite(
            agents=Composite(reward=Unbounded(shape=(E, M, 1), **f), shape=(E, M), device=d), shape=(E,), device=d
        )
        self.done_spec = Composite(done=flag(1), terminated=flag(1), truncated=flag(1), shape=(E,), device=d)

    # ------------------------------------------------------------------ EnvBase API
    def _set_seed(self, seed: int | None) -> None:
        self._gen.manual_seed(int(seed) if seed is not None else int(torch.seed()))

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None if tensordict is None else tensordict.get("_reset", None)
        mask = torch.ones(self.batch_size, dtype=torch.bool, device=self.device) if mask is None else mask.reshape(self.batch_size)
        self.world.reset(mask.to(self.device))
        return self._observe(with_reward=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get(("agents", "action"))
        self._check_action(action)
        self.world.advance(action)
        return self._observe(with_reward=True)

    # ------------------------------------------------------------------ helpers
    def _check_action(self, action: torch.Tensor) -> None:
        expected = (*self.batch_size, self.world.M)
        if not isinstance(action, torch.Tensor):
            raise ValueError(f"('agents','action') must be an integer tensor of shape {list(expected)}, got {type(action).__name__}")
        if tuple(action.shape) != expected or action.dtype.is_floating_point or action.dtype == torch.bool:
            raise ValueError(f"('agents','action') must be an integer tensor of shape {list(expected)}, got {action.dtype} {list(action.shape)}")
        if ((action < 0) | (action >= N_ACTIONS)).any():
            raise ValueError(f"('agents','action') must lie in 0..{N_ACTIONS - 1} (0 hover, 1 +x, 2 -x, 3 +y, 4 -y, 5 +z, 6 -z)")

    def _observe(self, with_reward: bool) -> TensorDictBase:
        w, d = self.world, self.device
        links = w.links()
        obs = observe(self.cfg, w.uav_pos, w.ue_pos, w.energy, links["active"], links["serving"], w.step, self._others)
        agents = {"observation": obs}
        if with_reward:
            agents["reward"] = links["reward"].unsqueeze(-1)
        done = (w.step >= self.cfg.episode_steps).unsqueeze(-1)
        info = {
            "ue_pos": w.ue_pos, "uav_pos": w.uav_pos, "energy": w.energy, "uav_active": links["active"],
            "ue_service": w.ue_service, "serving_uav": links["serving"], "rate_mbps": links["rate"], "qos": links["qos"],
            "support_rate": links["support"], "overlap": links["overlap"], "step": w.step.unsqueeze(-1),
        }
        # plain dicts with the device given: the cheapest way to build these (per-step overhead at small E)
        return TensorDict(
            {"agents": TensorDict(agents, batch_size=(*self.batch_size, w.M), device=d),
             "info": TensorDict(info, batch_size=self.batch_size, device=d),
             "done": done, "terminated": done.clone(), "truncated": torch.zeros_like(done)},
            batch_size=self.batch_size, device=d,
        )
