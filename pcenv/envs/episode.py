"""One episode of an environment: its conditions, its solver-rate record and its metrics.

The record holds, at every solver step, the time, each collector's vertical contact force, each
pantograph's total and its applied actuator force; :meth:`Episode.metrics` turns it into the EN 50367
statistics over the section (what ``info["episode_metrics"]`` and ``pcenv evaluate`` report) and
:meth:`Episode.record` into the arrays of ``env.episode_record()``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pcenv.metrics import force_statistics

METRICS = ("mean_N", "std_N", "stat_max_N", "stat_min_N", "max_N", "min_N", "loss_pct", "actuator_rms_N")


@dataclass
class Episode:
    speed_kmh: float
    uplift_scale: float
    tension_scale: float
    target_N: float
    n_steps: int
    entry: object  # the environment's cached system and stepper
    actuator: object
    k: int = 0  # control steps done
    done: bool = False
    rec_t: np.ndarray | None = None
    rec_F: np.ndarray | None = None  # (n_rec, n_p) pantograph totals
    rec_Fc: np.ndarray | None = None  # (n_rec, n_collectors_total) contact force per collector
    rec_act: np.ndarray | None = None  # (n_rec, n_p) applied actuator force
    n_rec: int = 0
    filt: dict = field(default_factory=dict)
    ft_hist: np.ndarray | None = None  # (H, n_coll_total) measured F_t
    act_hist: np.ndarray | None = None  # (A, n_p)
    prev_action: np.ndarray | None = None
    command_N: np.ndarray | None = None
    reward_zi: np.ndarray | None = None  # state of the reward's low-pass, per pantograph
    irregularity: object = None  # IrregularityParams of the episode

    def allocate(self, n_substeps: int, n_pantographs: int, n_collectors: int) -> None:
        """Room for the whole record: the initial state and every solver step."""
        n_rec = self.n_steps * n_substeps + 1
        self.rec_t = np.zeros(n_rec)
        self.rec_F = np.zeros((n_rec, n_pantographs))
        self.rec_Fc = np.zeros((n_rec, n_pantographs * n_collectors))
        self.rec_act = np.zeros((n_rec, n_pantographs))

    def append(self, t_s: float, true: dict, n_pantographs: int, n_collectors: int) -> None:
        """Record the state sensed now (``true``: :meth:`pcenv.envs.sensing.Sensing.sense`)."""
        i = self.n_rec
        self.rec_t[i] = t_s
        self.rec_Fc[i] = true["contact_N"]
        self.rec_F[i] = true["contact_N"].reshape(n_pantographs, n_collectors).sum(axis=1)
        self.rec_act[i] = true["actuator_N"]
        self.n_rec = i + 1

    def positions_m(self, t_s: np.ndarray, start_m: float, offsets_m) -> list[np.ndarray]:
        """Each pantograph's position along the line at the times ``t_s``."""
        return positions_m(self.entry.system.speed_m_s, t_s, start_m, offsets_m)

    def record(self, start_m: float, offsets_m, n_collectors: int) -> dict:
        """Copies of the solver-rate record (``env.episode_record()``)."""
        n, n_p = self.n_rec, len(offsets_m)
        t = self.rec_t[:n].copy()
        return {"t_s": t, "contact_force_N": self.rec_Fc[:n].reshape(n, n_p, n_collectors).copy(),
                "pantograph_force_N": self.rec_F[:n].copy(), "actuator_force_N": self.rec_act[:n].copy(),
                "position_m": np.stack(self.positions_m(t, start_m, offsets_m), axis=1)}

    def metrics(self, start_m: float, offsets_m, section_m, band_hz) -> dict:
        """EN 50367 statistics of each pantograph's total contact force over the section, and the
        actuator's RMS force there: {metric: (n_pantographs,) array}."""
        n = self.n_rec
        return episode_metrics(self.rec_t[:n], self.rec_F[:n], self.rec_act[:n], self.entry.system.speed_m_s,
                               start_m, offsets_m, section_m, band_hz)



def positions_m(speed_m_s: float, t_s, start_m: float, offsets_m) -> list:
    """Each pantograph's position along the line at the times ``t_s`` (the one formula)."""
    return [start_m - off + speed_m_s * t_s for off in offsets_m]


def episode_metrics(t_s: np.ndarray, pantograph_force_N: np.ndarray, actuator_force_N: np.ndarray,
                    speed_m_s: float, start_m: float, offsets_m, section_m, band_hz) -> dict:
    """EN 50367 statistics of each pantograph's total contact force (``pantograph_force_N``: (n,
    n_pantographs) at the times ``t_s``) over the section, and the actuator's RMS force there:
    {metric: (n_pantographs,) array}."""
    out = {k: np.zeros(len(offsets_m)) for k in METRICS}
    x0, x1 = section_m
    for p, x in enumerate(positions_m(speed_m_s, t_s, start_m, offsets_m)):
        stats = force_statistics(t_s, pantograph_force_N[:, p], x, section_m, band_hz)
        for key, value in stats.to_dict().items():
            out[key][p] = value
        inside = (x >= x0) & (x <= x1)
        out["actuator_rms_N"][p] = float(np.sqrt(np.mean(actuator_force_N[:, p][inside] ** 2)))
    return out
