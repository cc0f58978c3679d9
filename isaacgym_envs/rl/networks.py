"""rl_games network for dict observations (camera images plus a state vector): `network.name: actor_critic_dict`.

rl_games 1.6.5 carries dict observation spaces through its agent, experience buffer, minibatches, uint8 -> /255
conversion and (with `normalize_input`) a running mean/std per key, but its `actor_critic` network (A2CBuilder)
reads `obs` as one tensor. For an image alone that is enough (`cnn` with `permute_input: false`, since our images
are already (N, C, H, W)). For several keys this builder puts rl_games' own pieces together: the `cnn` section's
conv2d stack (`_build_conv`) encodes each image key, the flattened features are concatenated with the vector keys
in the observation's key order, and A2CBuilder's MLP and action / value heads (`mlp`, `space`, `separate`) follow.

rl_games' `normalize_input` cannot be used with dict observations in 1.6.5: its RunningMeanStdObs is passed to
torch.jit.script with an untyped `input`, which TorchScript takes for a Tensor, so building the model fails. This
network therefore keeps rl_games' RunningMeanStd for each vector key itself (`normalize_vectors`, default true),
updated in training passes exactly as rl_games' own input normalization is; images are not normalized (uint8
images arrive divided by 255).
"""

from __future__ import annotations

import torch
from rl_games.algos_torch import model_builder, network_builder
from rl_games.algos_torch.running_mean_std import RunningMeanStd
from torch import nn


class DictObsA2CBuilder(network_builder.A2CBuilder):
    def build(self, name, **kwargs):
        return DictObsA2CBuilder.Network(self.params, **kwargs)

    class Network(network_builder.A2CBuilder.Network):
        def __init__(self, params, **kwargs):
            input_shape = kwargs.pop("input_shape")
            if not isinstance(input_shape, dict):
                raise ValueError("network actor_critic_dict needs dict observations (task.env.observations with "
                                 "several entries); for one image or one vector use actor_critic")
            cnn = params.get("cnn")
            helper = network_builder.NetworkBuilder.BaseNetwork()  # rl_games' layer builders, before our init
            encoders, size = {}, 0
            for key, shape in input_shape.items():
                if len(shape) == 3:
                    if cnn is None:
                        raise ValueError(f"network actor_critic_dict: observation {key!r} is an image "
                                         f"{tuple(shape)}; add a cnn section (type: conv2d, convs: [...])")
                    encoder = helper._build_conv(ctype=cnn["type"], input_shape=shape, convs=cnn["convs"],
                                                 activation=cnn["activation"],
                                                 norm_func_name=params.get("normalization"))
                    size += helper._calc_input_size(tuple(shape), encoder)
                    encoders[key] = encoder
                elif len(shape) == 1:
                    size += shape[0]
                else:
                    raise ValueError(f"network actor_critic_dict: observation {key!r} has shape {tuple(shape)}; "
                                     f"allowed: (C, H, W) images and (D,) vectors")
            flat = {k: v for k, v in params.items() if k != "cnn"}
            super().__init__(flat, input_shape=(size,), **kwargs)
            self.obs_keys = list(input_shape)
            self.encoders = nn.ModuleDict(encoders)
            normalize = params.get("normalize_vectors", True)
            self.vector_norms = nn.ModuleDict({key: RunningMeanStd(tuple(shape)) for key, shape in input_shape.items()
                                               if normalize and len(shape) == 1})
            if cnn is not None:
                init = self.init_factory.create(**cnn.get("initializer", {"name": "default"}))
                for module in self.encoders.modules():
                    if isinstance(module, nn.Conv2d):
                        init(module.weight)
                        if module.bias is not None:
                            nn.init.zeros_(module.bias)

        def forward(self, obs_dict):
            obs = obs_dict["obs"]
            parts = []
            for key in self.obs_keys:
                if key in self.encoders:
                    parts.append(self.encoders[key](obs[key]).flatten(1))
                elif key in self.vector_norms:
                    with torch.no_grad():
                        parts.append(self.vector_norms[key](obs[key]))
                else:
                    parts.append(obs[key])
            return super().forward({**obs_dict, "obs": torch.cat(parts, dim=1)})


model_builder.register_network("actor_critic_dict", DictObsA2CBuilder)
