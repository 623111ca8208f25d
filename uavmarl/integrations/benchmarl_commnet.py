"""CommNet as a BenchMARL model: ``scripts/run_benchmarl.py --model commnet``, with any of BenchMARL's
algorithms. BenchMARL has GNN and DeepSets models but no CommNet.

Each agent's output reads every agent's observation through :class:`uavmarl.models.CommNet`
(Sukhbaatar et al., 2016): ``h_j = act(W_e o_j)``, then ``comm_layers`` layers
``h_j <- act(f([h_j, mean_{j' != j} h_j']))``, and a decoder shared by the rows,
``out_j = W_d h_j`` (``per_row``). With ``share_params`` (MAPPO's and IPPO's default for the
policy) one CommNet serves every agent and its outputs are permutation equivariant; without it
each agent has its own CommNet, batched with ``torch.vmap`` over stacked parameters, and agent
``m`` reads its own row's output. It needs per-agent inputs ``[*B, M, D]``: as a critic over a
global state it is refused with a message. Its settings are in configs/benchmarl/models/commnet.yaml.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Optional, Type

import torch
from benchmarl.models.common import Model, ModelConfig, parse_model_config
from benchmarl.utils import _read_yaml_config
from tensordict import TensorDict, TensorDictBase
from torch import nn

from uavmarl.models.commnet import CommNet
from uavmarl.schema import CONFIG_DIR

YAML = CONFIG_DIR / "benchmarl" / "models" / "commnet.yaml"


class CommNetModel(Model):
    """A BenchMARL :class:`~benchmarl.models.common.Model`: ``[*B, M, D] -> [*B, M, out]`` (see the module)."""

    def __init__(self, num_cells: int, comm_layers: int, activation_class: Type[nn.Module], activation_kwargs: dict | None,
                 **kwargs):
        super().__init__(**kwargs)
        activation_class = functools.partial(activation_class, **(activation_kwargs or {}))
        D = sum(spec.shape[-1] for spec in self.input_spec.values(True, True))
        nets = [CommNet(self.n_agents, D, self.output_leaf_spec.shape[-1], num_cells=num_cells, comm_layers=comm_layers,
                        activation_class=activation_class, device=self.device, per_row=True)
                for _ in range(1 if self.share_params else self.n_agents)]
        if self.share_params:
            self.net = nets[0]
        else:  # the agents' parameters stacked [M, ...], run in one vmap on a template without its own (as TorchRL's
            self.params = TensorDict.from_modules(*nets, as_module=True)  # MultiAgentNetBase does)
            TensorDict.from_module(nets[0]).data.to("meta").to_module(nets[0])
            self.__dict__["net"] = nets[0]  # not a submodule: its parameters are self.params

    def _perform_checks(self):
        super()._perform_checks()
        if not self.input_has_agent_dim:
            raise ValueError("the commnet model needs per-agent inputs [*B, n_agents, D]; as a critic over a global state "
                             "use another model (scripts/run_benchmarl.py --critic-model mlp)")
        if self.centralised:
            raise ValueError("the commnet model communicates between the agents' rows itself: give it centralised=False "
                             "(as a policy), or use --critic-model mlp for a centralised critic")

    def _forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = torch.cat([tensordict.get(k) for k in self.in_keys], -1)  # [*B, M, D]
        if self.share_params:
            out = self.net(obs)
        else:
            def one(params, x):
                with params.to_module(self.net):
                    return self.net(x)

            every = torch.vmap(one, in_dims=(0, None), out_dims=-3)(self.params, obs)  # [*B, M nets, M rows, out]
            out = every.diagonal(dim1=-3, dim2=-2).movedim(-1, -2)  # net m at row m
        tensordict.set(self.out_key, out)
        return tensordict


@dataclass
class CommNetConfig(ModelConfig):
    """The config of :class:`CommNetModel` (configs/benchmarl/models/commnet.yaml)."""

    num_cells: int = 64
    comm_layers: int = 4
    activation_class: Type[nn.Module] = nn.ReLU
    activation_kwargs: Optional[dict] = None

    def __post_init__(self):
        for name in ("num_cells", "comm_layers"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < (1 if name == "num_cells" else 0):
                raise ValueError(f"commnet model: {name} must be an integer >= {1 if name == 'num_cells' else 0}, got {value!r}")

    @staticmethod
    def associated_class():
        return CommNetModel

    @classmethod
    def get_from_yaml(cls, path: Optional[str] = None):
        return cls(**parse_model_config(_read_yaml_config(str(path or YAML))))
