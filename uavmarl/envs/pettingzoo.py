"""``UAVBSParallelEnv``: one world of :class:`~uavmarl.envs.UAVBSEnv` as a PettingZoo ``ParallelEnv``.

Agents ``uav_0 .. uav_{M-1}`` (agent ``M-1`` is the Proposed leader) act together each step
with ``Discrete(7)`` actions (0 hover, 1 +x, 2 -x, 3 +y, 4 -y, 5 +z, 6 -z) and observe
``Box(D,)`` float32 vectors (the layout of docs/model.md §2.9, ``D = 185`` by default).
Episodes last ``episode_steps`` steps (40 by default) and end with every agent terminated.
Needs the optional extra: ``pip install -e ".[pettingzoo]"``.

    from uavmarl.envs.pettingzoo import UAVBSParallelEnv
    env = UAVBSParallelEnv({"observability": "full"}, render_mode="rgb_array")
    obs, infos = env.reset(seed=0)
    obs, rewards, terminations, truncations, infos = env.step({a: 0 for a in env.agents})
    frame = env.render()   # uint8 [480, 480, 3]
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
import torch
from tensordict import TensorDict

try:
    from gymnasium import spaces
    from pettingzoo import ParallelEnv
except ImportError as err:  # pragma: no cover - exercised only without the extra
    raise ImportError('uavmarl.envs.pettingzoo needs pettingzoo and gymnasium: pip install -e ".[pettingzoo]"') from err

from uavmarl.envs.uavbs_env import UAVBSEnv
from uavmarl.envs.world import N_ACTIONS

# info entries of shape [1] in UAVBSEnv that are given as Python scalars here
_SCALAR_INFO = ("support_rate", "overlap", "step")


def observation_bounds(cfg: Any) -> tuple[np.ndarray, np.ndarray]:
    """Element-wise ``(low, high)`` float32 arrays ``[D]`` of one agent's observation.

    Own position / (L, L, H_max) and energy fraction lie in [0, 1]; relative offsets
    (Δx/L, Δy/L, Δz/H_max) in [-1, 1]; a 3-D distance / L in [0, sqrt(2 + (H_max/L)^2)];
    visible/active/served flags and ``t/T`` in [0, 1]. ``cfg`` is the env's namespace."""
    offset = cfg.obs_features == "offset"
    pos_low, pos_high = ([-1.0] * 3, [1.0] * 3) if offset else ([0.0], [math.sqrt(2.0 + (cfg.max_altitude_m / cfg.map_size_m) ** 2)])
    low, high = [0.0] * 4, [1.0] * 4
    for _ in range(cfg.n_agents + cfg.n_nonagents - 1):  # other UAVs: position, visible, active
        low += pos_low + [0.0, 0.0]
        high += pos_high + [1.0, 1.0]
    for _ in range(cfg.n_ues):  # UEs: position, visible, served by anyone, served by me
        low += pos_low + [0.0] * 3
        high += pos_high + [1.0] * 3
    if cfg.obs_time:
        low.append(0.0)
        high.append(1.0)
    return np.asarray(low, dtype=np.float32), np.asarray(high, dtype=np.float32)


class UAVBSParallelEnv(ParallelEnv):
    """A PettingZoo ``ParallelEnv`` over one world of :class:`UAVBSEnv` (``num_envs=1``).

    Args:
        cfg: env config, as for :class:`UAVBSEnv` (a dict with any subset of the keys of
            ``configs/env/pomdp.yaml``, the ``env`` node of a composed config, or ``None``).
        render_mode: ``None`` or ``"rgb_array"`` (:meth:`render` returns the map as
            ``uint8 [480, 480, 3]``, drawn by ``uavmarl.envs.render.draw_map``).
        device: where the world's tensors live; everything returned is NumPy on the CPU.
        seed: seed of the world's generator when :meth:`reset` is called without one.

    Per agent: the observation is ``float32 [D]`` inside :meth:`observation_space`; the
    reward is the agent's ``r_m = r_e · r_u · r_c`` (docs/model.md §2.8) as a float; ``infos[agent]``
    holds the world after the step, the same for every agent: ``ue_pos [N,3]`` and
    ``uav_pos [J,3]`` metres (float32), ``energy [M]`` battery fractions, ``uav_active [J]``
    bool, ``ue_service [N]`` int64 (0 video, 1 gaming, 2 web, 3 voip), ``serving_uav [N]``
    int64 (-1 unserved), ``rate_mbps [N]``, ``qos [N]``, and the floats ``support_rate``
    (τ), ``overlap`` (ω) and the int ``step``. :meth:`state` is every agent's observation
    concatenated, ``float32 [M·D]``.
    """

    metadata = {"name": "uavbs_v0", "render_modes": ["rgb_array"], "render_fps": 3, "is_parallelizable": True}

    def __init__(self, cfg: Mapping[str, Any] | None = None, *, render_mode: str | None = None, device: Any = "cpu",
                 seed: int | None = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.world_env = UAVBSEnv(cfg, num_envs=1, device=device, seed=seed)
        self.cfg = self.world_env.cfg
        M = self.world_env.n_agents
        self.possible_agents = [f"uav_{m}" for m in range(M)]
        self.agents: list[str] = []
        low, high = observation_bounds(self.cfg)
        self.observation_spaces = {a: spaces.Box(low=low, high=high, dtype=np.float32) for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(N_ACTIONS) for a in self.possible_agents}
        self.state_space = spaces.Box(low=np.tile(low, M), high=np.tile(high, M), dtype=np.float32)
        self._obs = np.zeros((M, low.shape[0]), dtype=np.float32)
        self._history: dict[str, list[np.ndarray]] = {}
        self._figure = None

    # ------------------------------------------------------------------ PettingZoo API
    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Start a new episode; ``seed`` reseeds the world's generator (same seed, same
        episode under the same actions). ``options`` is accepted and unused."""
        if seed is not None:
            self.world_env.set_seed(int(seed))
        td = self.world_env.reset()
        self.agents = list(self.possible_agents)
        self._history = {k: [] for k in ("ue_pos", "uav_pos", "uav_active", "serving_uav")}
        obs, infos = self._unpack(td)
        return obs, infos

    def step(self, actions: Mapping[str, Any]):
        """Advance the world by one step (Δt = 45 s) with one action per live agent."""
        if not self.agents:
            raise RuntimeError("the episode is over (or reset() was never called): call reset() first")
        unknown = sorted(set(actions) - set(self.agents))
        missing = [a for a in self.agents if a not in actions]
        if unknown or missing:
            raise ValueError(f"actions must name every live agent {self.agents} once; missing {missing}, unknown {unknown}")
        act = torch.empty(1, len(self.possible_agents), dtype=torch.int64)
        for m, agent in enumerate(self.possible_agents):
            a = actions[agent]
            try:
                ok = not isinstance(a, (bool, np.bool_)) and int(a) == a and 0 <= int(a) < N_ACTIONS
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"action of {agent} must be an integer in 0..{N_ACTIONS - 1}, got {a!r}")
            act[0, m] = int(a)
        out = self.world_env.step(TensorDict({"agents": TensorDict({"action": act.to(self.world_env.device)}, batch_size=(1, act.shape[1]))},
                                             batch_size=(1,), device=self.world_env.device))["next"]
        obs, infos = self._unpack(out)
        reward = out.get(("agents", "reward")).reshape(-1).cpu().tolist()
        terminated = bool(out.get("terminated").reshape(()))
        truncated = bool(out.get("truncated").reshape(()))
        agents = self.agents
        rewards = {a: float(reward[int(a.rsplit("_", 1)[1])]) for a in agents}
        terminations = {a: terminated for a in agents}
        truncations = {a: truncated for a in agents}
        if terminated or truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """Every agent's current observation, concatenated: ``float32 [M·D]``."""
        return self._obs.reshape(-1).copy()

    def render(self) -> np.ndarray | None:
        """The map at the current step: ``uint8 [480, 480, 3]`` (UEs coloured by who serves
        them, agents with their path so far and coverage disks, non-agents); ``None`` when
        ``render_mode`` is ``None``."""
        if self.render_mode is None:
            import warnings

            warnings.warn("render() called with render_mode=None; pass render_mode='rgb_array' to the constructor", stacklevel=2)
            return None
        if not self._history or not self._history["uav_pos"]:
            raise RuntimeError("call reset() before render()")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from uavmarl.envs.render import FRAME_SIZE, GIF_DPI, draw_map

        if self._figure is None:
            fig = Figure(figsize=FRAME_SIZE, dpi=GIF_DPI)
            FigureCanvasAgg(fig)
            fig.subplots_adjust(left=0.13, right=0.96, bottom=0.1, top=0.9)
            self._figure = (fig, fig.add_subplot())
        fig, ax = self._figure
        ax.clear()
        rec = {k: np.stack(v) for k, v in self._history.items()}
        draw_map(ax, rec, len(self._history["uav_pos"]) - 1, self.cfg, len(self.possible_agents), small=False)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        self._figure = None

    # ------------------------------------------------------------------ helpers
    def _unpack(self, td) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        self._obs = td.get(("agents", "observation"))[0].cpu().numpy().astype(np.float32, copy=True)
        info = {k: v[0].cpu().numpy() for k, v in td.get("info").items()}
        for k in _SCALAR_INFO:
            info[k] = info[k].reshape(()).item()
        for k, hist in self._history.items():
            hist.append(info[k].copy())
        obs = {a: self._obs[m].copy() for m, a in enumerate(self.possible_agents)}
        infos = {a: {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in info.items()} for a in self.possible_agents}
        return obs, infos
