"""The episode record and its metrics against closed forms (a synthetic record, no simulation)."""

from __future__ import annotations

import types

import numpy as np
import pytest

from pcenv.envs.episode import METRICS, Episode


def _episode(speed_m_s=100.0, dt=1e-3, duration=3.0, n_p=2, n_c=2):
    entry = types.SimpleNamespace(system=types.SimpleNamespace(speed_m_s=speed_m_s))
    n_sub = 2
    ep = Episode(speed_kmh=speed_m_s * 3.6, uplift_scale=1.0, tension_scale=1.0, target_N=150.0,
                 n_steps=int(round(duration / dt / n_sub)), entry=entry, actuator=None)
    ep.allocate(n_sub, n_p, n_c)
    return ep, dt


def test_allocate_and_append_keep_the_totals():
    ep, dt = _episode()
    assert ep.rec_t.shape == (ep.n_steps * 2 + 1,) and ep.rec_Fc.shape == (ep.n_steps * 2 + 1, 4)
    ep.append(0.0, {"contact_N": np.array([10.0, 20.0, 30.0, 45.0]), "actuator_N": np.array([1.0, -2.0])}, 2, 2)
    assert ep.n_rec == 1
    assert ep.rec_F[0].tolist() == [30.0, 75.0] and ep.rec_act[0].tolist() == [1.0, -2.0]


def test_metrics_of_a_sinusoidal_force_are_its_closed_forms():
    ep, dt = _episode()
    n = ep.rec_t.size
    t = np.arange(n) * dt
    mean, amp, f = 150.0, 30.0, 5.0  # 5 Hz: inside the 0-20 Hz band
    ep.rec_t[:] = t
    ep.rec_F[:, 0] = mean + amp * np.sin(2 * np.pi * f * t)
    ep.rec_F[:, 1] = mean  # constant: no fluctuation
    ep.rec_act[:, 0] = 12.0 * np.cos(2 * np.pi * f * t)
    ep.n_rec = n
    offsets = (0.0, 50.0)
    start = 60.0
    # one second of the record in the section for both pantographs (x = start - off + v t)
    m = ep.metrics(start, offsets, (160.0, 260.0), (0.0, 20.0))
    assert set(m) == set(METRICS)
    assert m["mean_N"][0] == pytest.approx(mean, abs=0.05)
    assert m["std_N"][0] == pytest.approx(amp / np.sqrt(2.0), rel=0.01)
    assert m["std_N"][1] == pytest.approx(0.0, abs=1e-6) and m["mean_N"][1] == pytest.approx(mean)
    assert m["max_N"][0] == pytest.approx(mean + amp, abs=0.1) and m["min_N"][0] == pytest.approx(mean - amp, abs=0.1)
    assert m["loss_pct"].tolist() == [0.0, 0.0]
    assert m["actuator_rms_N"][0] == pytest.approx(12.0 / np.sqrt(2.0), rel=0.01)
    assert m["actuator_rms_N"][1] == 0.0


def test_record_positions_follow_the_speed_and_the_offsets():
    ep, dt = _episode(speed_m_s=50.0)
    for k in range(3):
        ep.append(k * dt, {"contact_N": np.full(4, 1.0), "actuator_N": np.zeros(2)}, 2, 2)
    rec = ep.record(10.0, (0.0, 200.0), 2)
    assert rec["contact_force_N"].shape == (3, 2, 2)
    assert rec["position_m"][:, 0].tolist() == pytest.approx([10.0, 10.05, 10.1])
    assert rec["position_m"][:, 1].tolist() == pytest.approx([-190.0, -189.95, -189.9])
    rec["t_s"][0] = 99.0  # copies
    assert ep.rec_t[0] == 0.0
