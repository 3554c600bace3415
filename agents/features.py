"""Policy features: the observation plus harmonics of the span phase.

The disturbance a pantograph meets repeats with the span: its harmonics up to about 20 Hz are what a
controller must anticipate (at 350 km/h on 50 m spans that is the 10th harmonic). An MLP fed
sin/cos of the phase learns such high harmonics slowly (spectral bias); giving it
sin(h phi), cos(h phi) for h = 2..H lets it build a span-periodic feedforward directly. The phase
is read back from the observation's ``span_sin``/``span_cos`` entries, so the features need no
change to the environment and evaluate from the observation alone.
"""

from __future__ import annotations

import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor


class PhaseHarmonics(BaseFeaturesExtractor):
    """Features = [obs, sin(h phi_p), cos(h phi_p) for every pantograph p and h = 2..harmonics].

    ``phase_pairs``: [[sin_index, cos_index], ...] per pantograph, indices into the observation
    (``env.unwrapped.observation_names`` names them ``p<p>.span_sin`` and ``p<p>.span_cos``).
    An observation normaliser in front scales both entries alike (their means are ~0), so the angle
    read back by atan2 is the phase."""

    def __init__(self, observation_space: spaces.Box, phase_pairs, harmonics: int = 12):
        pairs = [tuple(int(i) for i in p) for p in phase_pairs]
        n_obs = int(observation_space.shape[0])
        if not pairs or any(len(p) != 2 or not all(0 <= i < n_obs for i in p) for p in pairs):
            raise ValueError(f"PhaseHarmonics.phase_pairs={phase_pairs!r}: must be [[sin_index, cos_index], ...] "
                             f"within the {n_obs} observation entries")
        if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 2:
            raise ValueError(f"PhaseHarmonics.harmonics={harmonics!r}: must be an integer >= 2")
        super().__init__(observation_space, n_obs + 2 * len(pairs) * (harmonics - 1))
        self.register_buffer("_sin", torch.tensor([p[0] for p in pairs]), persistent=False)
        self.register_buffer("_cos", torch.tensor([p[1] for p in pairs]), persistent=False)
        self.register_buffer("_h", torch.arange(2, harmonics + 1, dtype=torch.float32), persistent=False)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        phi = torch.atan2(obs[:, self._sin], obs[:, self._cos])  # (B, n_p)
        arg = phi[..., None] * self._h  # (B, n_p, H-1)
        return torch.cat([obs, torch.sin(arg).flatten(1), torch.cos(arg).flatten(1)], dim=1)
