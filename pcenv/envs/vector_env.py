"""Native Gymnasium vector environments: many copies of one environment stepped in one compiled call.

``gym.make_vec("pcenv/Pantograph-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)``
makes a :class:`PantographVectorEnv` (likewise for the other ids). Every copy is the single
environment made with ``kwargs``: its episodes are drawn and reset by that environment's own code,
from the copy's own random generator (seeded like :class:`gymnasium.vector.SyncVectorEnv` seeds
its environments: ``seed + i``, or a list of seeds), and its state is loaded into a slot of a
:class:`pcenv.solver.modal.batch.ModalBatch`. A step is one compiled call per chunk of copies
(:mod:`pcenv.envs.fused_step`; ``threads`` hands the chunks out to that many threads): the actuator,
the kernel's solver steps, the record, the reward (and its low-pass), sensors, noise, histories,
observation and mean force, so the end of a step runs on the threads beside the physics. That path
applies where every sum of a step's samples has fewer than eight terms (numpy adds those in order)
and there is neither sensor low-pass nor the privileged wire signals; otherwise the actuator and
the kernel are compiled and the rest is numpy over the copies (:mod:`pcenv.envs.batch`, compiled
record, reward and observation where exact). A copy whose solver fails ends its step on the numpy
path. ``info`` is numpy. Copy i gives the numbers of a single environment reset with copy i's seed
and stepped with copy i's actions, to the bit (``tests/envs/test_vector_env.py``).

Each tension scale is another catenary (another modal model): copies are grouped by tension, one
batch per level of ``tension_scale_levels``; a step calls the kernel once per group in use (the
threads share out every group's copies together).
A continuous tension range (no ``tension_scale_levels``) would make every episode a new catenary
and is refused, with a clear error; so is a ``tension_scale`` reset option off the levels, another
solver than the modal one (``stepper_factory`` or ``solver.kind``), and ``render_mode``.
"""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from pcenv.config.loader import ArgumentError
from pcenv.envs.batch import BatchActuator, BatchSensing, NoiseStreams, reward_terms_batch, total_reward_batch
from pcenv.envs.batch_jit import SEQUENTIAL_MAX, clip_actions, mean_over_steps, observe, record, reward
from pcenv.envs.episode import episode_metrics, positions_m
from pcenv.envs.fused_step import STEP_ROWS, StepBuffers, info_layout
from pcenv.envs.pantograph_env import DoublePantographEnv, PantographEnv, PantographLiteEnv, _short
from pcenv.envs.reward import MARGIN_SHARE, REWARD_TERMS, SIGMA_SHARE, reward_terms
from pcenv.solver.modal import ModalStepper
from pcenv.solver.modal.batch import GroupedBatch

AUTORESET_MODES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP,
                   "disabled": AutoresetMode.DISABLED}


def _mode(value) -> AutoresetMode:
    if isinstance(value, AutoresetMode):
        return value
    if isinstance(value, str) and value.lower() in AUTORESET_MODES:
        return AUTORESET_MODES[value.lower()]
    raise ArgumentError("autoreset_mode", value, f"must be an AutoresetMode or one of {list(AUTORESET_MODES)}")


def _unmask(infos: dict, b: int) -> None:
    """Clear copy b's masks in a vector info (nested dicts too)."""
    for key, value in infos.items():
        if key.startswith("_"):
            value[b] = False
        elif isinstance(value, dict):
            _unmask(value, b)


class PantographVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of ``pcenv/Pantograph-v0`` (made with ``**kwargs``), stepped together.

    ``threads``: the copies are split into that many chunks, stepped in parallel by the compiled
    kernel (1: one core). ``autoreset_mode``: Gymnasium's "next_step" (default), "same_step" or
    "disabled" (then ``reset(options={"reset_mask": mask})`` resets the copies of the mask).
    ``info`` is in Gymnasium's vector format (a ``_key`` mask beside every key); a copy's
    ``episode_metrics`` come at its last step."""

    ENV_CLASS = PantographEnv
    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, *, threads: int = 1, autoreset_mode="next_step", **kwargs):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ArgumentError("num_envs", num_envs, "must be an integer >= 1")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ArgumentError("threads", threads, "must be an integer >= 1 (the cores to step the copies on)")
        if kwargs.get("render_mode") is not None:
            raise ArgumentError("render_mode", kwargs["render_mode"], "must be None: the vector environment does not "
                                "render; render one copy with the single environment")
        self.autoreset_mode = _mode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.num_envs, self.threads = int(num_envs), int(threads)
        self.env = env = self.ENV_CLASS(**kwargs)  # the configuration, its checks and the episodes' set-up
        if env.stepper_factory is not None:
            raise ArgumentError("stepper_factory", env.stepper_factory,
                                "must be None (the modal solver): the vector environment steps the modal solver's "
                                "compiled kernel")
        if env.scenario.solver.kind != "modal":
            raise ArgumentError("solver.kind", env.scenario.solver.kind,
                                "must be 'modal' (it was set by overrides or by stepper_factory=reference_stepper): "
                                "the vector environment steps the modal solver's compiled kernel")
        lo, hi = env.tension_scale_range
        if hi > lo and env.tension_scale_levels is None:
            raise ArgumentError("tension_scale", kwargs.get("tension_scale"),
                                "a range needs tension_scale_levels: each tension is another catenary (another "
                                "modal model), and the vector environment steps one batch per level")
        self._levels = (np.linspace(lo, hi, env.tension_scale_levels) if hi > lo else np.array([lo])).tolist()
        env.max_cached_systems = max(env.max_cached_systems, len(self._levels))  # (a reset rebuilds none)
        self.single_observation_space = env.observation_space
        self.single_action_space = env.action_space
        self.observation_space = batch_space(env.observation_space, self.num_envs)
        self.action_space = batch_space(env.action_space, self.num_envs)
        self.render_mode = None
        self.closed = False
        B, n_p, nc = self.num_envs, env.n_pantographs, env.n_collectors
        self.n_pantographs, self.n_coll = n_p, n_p * nc
        self._rngs = [None] * B
        self._batch = GroupedBatch(B, env.n_substeps, self.threads, max_groups=len(self._levels))
        self._set_up = False
        self._fusable = False  # the whole step in one compiled call (fused_step), set at the first reset
        self._bufs: StepBuffers | None = None
        self._act: BatchActuator | None = None
        self._sense: BatchSensing | None = None
        self._started = np.zeros(B, dtype=bool)
        self._all_started = False
        self._every = np.arange(B)  # (the rows of a step where no copy resets)
        self._done = np.zeros(B, dtype=bool)
        self._k = np.zeros(B, dtype=np.int64)
        self._n_steps = np.zeros(B, dtype=np.int64)
        self._n_rec = np.zeros(B, dtype=np.int64)
        self._speed_kmh = np.zeros(B)
        self._speed_m_s = np.zeros(B)
        self._target = np.zeros(B)
        self._prev = np.zeros((B, n_p))
        self._act_hist = np.zeros((B, env.action_history_len, n_p))
        self._ft_hist = np.zeros((B, env.history_len, self.n_coll))
        self._filt: dict = {}
        self._reward_zi = None
        self._rec_len = 0
        self._irregularity: list = [None] * B
        self._last_obs = np.zeros((B,) + self.single_observation_space.shape, dtype=np.float32)

    # ------------------------------------------------------------------ set-up
    def _setup(self, entry) -> None:
        """The batch, at the first reset (the single environment's system exists then)."""
        env, B = self.env, self.num_envs
        self._set_up = True
        self._act = BatchActuator(env._ep.actuator, B)
        self._sense = BatchSensing(env.sensing, entry.pans, entry.mass, entry.system.catenary.n_dof)
        self._noise = NoiseStreams(B, len(env.sensing.noisy))
        self._flat = entry.flat
        m = max(p.idx_p.size for p in entry.pans)
        self._idx = np.zeros((len(entry.pans), m), dtype=np.int64)
        self._w = np.zeros((len(entry.pans), m))
        self._n_idx = np.array([p.idx_p.size for p in entry.pans], dtype=np.int64)
        for i, p in enumerate(entry.pans):
            self._idx[i, :p.idx_p.size], self._w[i, :p.idx_p.size] = p.idx_p, p.w
        # the compiled record and reward add a step's samples in order: what numpy does below 8 terms
        n_p, n_sub = self.n_pantographs, env.n_substeps
        self._compiled = max(n_sub * n_p, n_sub, n_p * env.n_collectors) <= SEQUENTIAL_MAX
        self._fusable = self._compiled and not env.sensing.filtering and not env.sensing.wire
        self._filt = {g: np.zeros((B,) + v.shape) for g, v in env._ep.filt.items()}
        if env.reward_cutoff_hz is not None:
            zi = env._ep.reward_zi
            self._reward_zi = np.zeros((zi.shape[0], B) + zi.shape[1:])

    def _records(self, n_rec: int) -> None:
        """Room for records of ``n_rec`` rows per copy (grown, keeping what is there)."""
        if n_rec <= self._rec_len:
            return
        B, n_p = self.num_envs, self.n_pantographs
        new = {"t": np.zeros((B, n_rec)), "F": np.zeros((B, n_rec, n_p)), "Fc": np.zeros((B, n_rec, self.n_coll)),
               "act": np.zeros((B, n_rec, n_p))}
        if self._rec_len:
            for key, old in (("t", self._rec_t), ("F", self._rec_F), ("Fc", self._rec_Fc), ("act", self._rec_act)):
                new[key][:, :self._rec_len] = old
        self._rec_t, self._rec_F, self._rec_Fc, self._rec_act = new["t"], new["F"], new["Fc"], new["act"]
        self._rec_len = n_rec
        self._bufs = None  # (the fused step's buffers hold the records)

    # ------------------------------------------------------------------ reset
    def reset(self, *, seed=None, options=None):
        """Reset the copies (all, or those of ``options["reset_mask"]``); ``seed``: an int (copy i
        gets seed + i), a list of ints or None per copy, or None. The other options are the single
        environment's reset options, for every copy reset."""
        self._check_open()
        B = self.num_envs
        opts = dict(options or {}) if options is None or isinstance(options, dict) else options
        if not isinstance(opts, dict):
            raise ArgumentError("options", options, "must be None or a dict")
        mask = opts.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(B, dtype=bool)
        else:
            mask = np.asarray(mask)
            if mask.shape != (B,) or mask.dtype != np.bool_:
                raise ArgumentError("options['reset_mask']", _short(mask), f"must be a bool array of shape ({B},)")
        if seed is None:
            seeds = [None] * B
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(B)]
        elif isinstance(seed, (list, tuple, np.ndarray)) and len(seed) == B:
            seeds = [None if s is None else int(s) for s in seed]
        else:
            raise ArgumentError("seed", _short(seed), f"must be None, an int or a list of {B} ints (or None)")
        opts = self._checked_options(opts)  # (before any copy is touched)
        if seed is not None:
            super().reset(seed=seeds[0])
        rows = np.flatnonzero(mask)
        obs = np.zeros((B,) + self.single_observation_space.shape, dtype=np.float32)
        infos: dict = {}
        for b in rows.tolist():
            o, info = self._reset_copy(b, seeds[b], opts)
            obs[b] = o
            infos = self._add_reset_info(infos, info, b)
        if not mask.all():
            obs[~mask] = self._last_obs[~mask]
        self._last_obs = obs.copy()
        return obs, infos

    def _checked_options(self, options: dict) -> dict:
        """The single environment's reset options, checked, and a tension among the levels."""
        opts = self.env._check_options(options or None)
        if "tension_scale" in opts and opts["tension_scale"] not in self._levels:
            raise ArgumentError("options['tension_scale']", opts["tension_scale"],
                                f"must equal one of the environment's tension levels exactly "
                                f"({', '.join(repr(x) for x in self._levels)}): another tension is another "
                                "catenary, which the vector environment has no batch for")
        return opts

    def _reset_copy(self, b: int, seed, opts: dict):
        """Reset copy b with the single environment's own code (its generator, its checked options)."""
        env = self.env
        if self._set_up:  # an episode in progress: its generator as if it had drawn step by step
            self._noise.stop(b)
        if seed is not None or self._rngs[b] is None:
            self._rngs[b], _ = gym.utils.seeding.np_random(seed)
        env._np_random = self._rngs[b]
        env._ep = None
        o, info = env._begin(opts)
        ep = env._ep
        if not isinstance(ep.entry.stepper, ModalStepper):  # pragma: no cover - refused in __init__
            raise ArgumentError("stepper_factory", type(ep.entry.stepper).__name__, "must give a ModalStepper")
        if not self._set_up:
            self._setup(ep.entry)
        self._batch.load(b, float(ep.tension_scale), ep.entry.stepper)
        self._act.reset_copy(b)
        self._records(ep.rec_t.size)
        self._rec_t[b, 0], self._rec_F[b, 0], self._rec_Fc[b, 0], self._rec_act[b, 0] = (
            ep.rec_t[0], ep.rec_F[0], ep.rec_Fc[0], ep.rec_act[0])
        self._n_rec[b] = 1
        self._k[b], self._n_steps[b] = 0, ep.n_steps
        self._speed_kmh[b], self._speed_m_s[b], self._target[b] = ep.speed_kmh, ep.entry.system.speed_m_s, ep.target_N
        self._prev[b] = ep.prev_action
        self._act_hist[b], self._ft_hist[b] = ep.act_hist, ep.ft_hist
        for g, v in ep.filt.items():
            self._filt[g][b] = v
        if self._reward_zi is not None:
            self._reward_zi[:, b] = ep.reward_zi
        self._irregularity[b] = ep.irregularity
        self._noise.start(b, self._rngs[b], ep.n_steps)
        self._started[b], self._done[b] = True, False
        env._ep = None
        return o, info

    # ------------------------------------------------------------------ step
    def _check_actions(self, actions, rows: np.ndarray) -> np.ndarray:
        B, n = self.num_envs, self.n_pantographs
        allowed = f"must be a numeric array of shape ({B}, {n}): one action in [-1, 1] per copy and pantograph"
        try:
            raw = np.asarray(actions)
        except Exception:
            raise ArgumentError("actions", _short(actions), allowed) from None
        if raw.dtype.kind not in "iuf":
            raise ArgumentError("actions", _short(actions), f"has dtype {raw.dtype}: {allowed}")
        if raw.shape != (B, n):
            raise ArgumentError("actions", f"an array of shape {raw.shape}", allowed)
        if raw.dtype == np.float32 or raw.dtype == np.float64:  # (SB3's and most callers' actions)
            out = np.empty((B, n))
            if clip_actions(raw, out):
                return out
        finite = np.isfinite(raw)
        bad = np.zeros(0, dtype=bool) if finite.all() else ~finite[rows].all(axis=1)
        if bad.any():
            b = int(rows[np.flatnonzero(bad)[0]])
            raise ArgumentError(f"actions[{b}]", _short(raw[b].tolist()),
                                f"copy {b}'s action must be finite (NaN/inf given); values in [-1, 1], "
                                "out-of-range values are clipped")
        return np.minimum(np.maximum(raw, -1.0), 1.0).astype(float)

    def step(self, actions):
        self._check_open()
        B = self.num_envs
        if not self._all_started:
            if not self._started.all():
                raise RuntimeError("call reset() before step() (every copy must have been reset)")
            self._all_started = True
        resetting = None  # (the copies that reset this step instead of stepping: next-step autoreset)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            if self._done.any():
                resetting = self._done.copy()
        elif self._done.any():
            b = int(np.flatnonzero(self._done)[0])
            raise RuntimeError(f"copy {b}'s episode is over; with autoreset_mode 'disabled' reset it first "
                               "(reset(options={'reset_mask': mask}))")
        rows = self._every if resetting is None else np.flatnonzero(~resetting)
        a = self._check_actions(actions, rows)
        obs = np.zeros((B,) + self.single_observation_space.shape, dtype=np.float32)
        rewards = np.zeros(B)
        terminated = np.zeros(B, dtype=bool)
        truncated = np.zeros(B, dtype=bool)
        infos: dict = {}
        if rows.size:
            self._advance(a, rows, obs, rewards, terminated, truncated, infos)
        for b in (np.flatnonzero(resetting).tolist() if rows.size < B else ()):
            o, info = self._reset_copy(b, None, {})
            obs[b] = o
            infos = self._add_reset_info(infos, info, b)
        done = terminated | truncated
        self._done = done
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            for b in np.flatnonzero(done).tolist():
                final_info = self._copy_info(infos, b)
                _unmask(infos, b)  # (the top level: the reset's info alone, as SyncVectorEnv's)
                o, info = self._reset_copy(b, None, {})
                info["final_obs"], info["final_info"] = obs[b].copy(), final_info
                obs[b] = o
                infos = self._add_reset_info(infos, info, b)
            self._done[:] = False
        self._last_obs = obs.copy()
        return obs, rewards, terminated, truncated, infos

    def _add_reset_info(self, infos: dict, info: dict, b: int) -> dict:
        """``_add_info`` of a reset's info; ``surface_irregularity`` (a dict whose arrays differ in
        length between episodes) goes into an object array, one dict per copy."""
        info = dict(info)
        drawn = info.pop("surface_irregularity", None)
        if drawn is not None:
            infos.setdefault("surface_irregularity", np.full(self.num_envs, None, dtype=object))[b] = drawn
            infos.setdefault("_surface_irregularity", np.zeros(self.num_envs, dtype=bool))[b] = True
        return self._add_info(infos, info, b)

    @staticmethod
    def _copy_info(infos: dict, b: int) -> dict:
        """Copy b's entries of vector ``infos`` as a single environment's info."""
        out = {}
        for k, v in infos.items():
            if k.startswith("_") or not infos[f"_{k}"][b]:
                continue
            out[k] = PantographVectorEnv._copy_info(v, b) if isinstance(v, dict) else copy.copy(v[b])
        return out

    def _advance(self, a, rows, obs, rewards, terminated, truncated, infos) -> None:
        """One control step of the copies ``rows`` (the single environment's ``_advance`` per copy).
        Where :mod:`pcenv.envs.fused_step` applies, the whole step in one compiled call per chunk of
        copies (on the batch's threads), a copy whose solver failed finished by :meth:`_end_numpy`;
        otherwise the actuator and the kernel, then :meth:`_end_numpy` for all."""
        env, batch = self.env, self._batch
        n_sub, fmax = env.n_substeps, env.actuator_params.max_force_N
        sel = slice(None) if rows.size == self.num_envs else rows  # (views where every copy steps)
        cmd = a * float(fmax)  # (action_to_command_N's numbers: ``a`` is clipped already)
        z = self._noise.take(sel)  # (the draws do not depend on the step: taken first)
        step0 = batch.step[sel].copy()
        if not self._fusable:
            f_act = self._act.run(cmd, n_sub, batch.f_extra, self._idx, self._w, self._n_idx)  # (B, n_sub, n_p)
            out = batch.run(rows)
            self._end_numpy(a, rows, cmd, f_act, step0, out, z, obs, rewards, terminated, truncated, infos)
            return
        S = self._buffers()
        S.cmd[sel], S.a[sel], S.z[sel] = cmd[sel], a[sel], z
        S.head[0] = act_head = self._act._head
        out = batch.run(rows, STEP_ROWS, (S,))
        delay = self._act.delay_steps
        self._act._head = (act_head + n_sub) % delay if delay else act_head
        ok = S.ok if rows.size == self.num_envs else S.ok[rows]
        if ok.all():
            self._end_fused(rows, obs, rewards, truncated, infos)
            return
        k_ok = np.flatnonzero(ok)
        if k_ok.size:
            self._end_fused(rows[k_ok], obs, rewards, truncated, infos)
        k_bad = np.flatnonzero(~ok)
        self._end_numpy(a, rows[k_bad], cmd, S.f_act, step0[k_bad], out, z[k_bad], obs, rewards, terminated,
                        truncated, infos)

    def _buffers(self) -> StepBuffers:
        """The fused step's buffers (made again after the records grew)."""
        if self._bufs is not None:
            return self._bufs
        env, B, n_p = self.env, self.num_envs, self.n_pantographs
        n_sub = env.n_substeps
        act, sense, lay, f = self._act, self._sense, self._sense.layout, self._filt
        n_acc = lay.acc_rows.shape[0]
        limited, dmax = act.rate_limit()
        sensing, w = env.sensing, env.reward_weights
        use_sos = env.reward_cutoff_hz is not None
        n_sec = env._reward_sos.shape[0] if use_sos else 0
        self._bufs = StepBuffers(
            cmd=np.zeros((B, n_p)), a=np.zeros((B, n_p)), z=np.zeros((B, self._noise.n_noisy)),
            head=np.zeros(1, dtype=np.int64), force=act.force_N, line=act._line, k_act=float(act._k),
            dmax=dmax, limited=limited, fmax=float(env.actuator_params.max_force_N), idx=self._idx, w_dir=self._w,
            n_idx=self._n_idx,
            f_act=np.zeros((B, n_sub, n_p)), n_rec=self._n_rec, flat=bool(self._flat), nc=int(env.n_collectors),
            rec_t=self._rec_t, rec_Fc=self._rec_Fc, rec_F=self._rec_F, rec_act=self._rec_act,
            lam=np.zeros((B, n_sub, self.n_coll)), F=np.zeros((B, n_sub, n_p)), use_sos=use_sos,
            sos=np.ascontiguousarray(env._reward_sos, dtype=float) if use_sos else np.zeros((0, 6)),
            zi=self._reward_zi if use_sos else np.zeros((0, B, 2, n_p)), F_rew=np.zeros((B, n_sub, n_p)),
            target=self._target,
            weights=np.array([w["force"], w["contact_loss"], w["effort"], w["rate"], w["force_hf"],
                              w["contact_margin"]], dtype=float),
            sigma_share=float(SIGMA_SHARE), margin_share=float(MARGIN_SHARE), prev=self._prev,
            terms=np.zeros((len(REWARD_TERMS), B)), total=np.zeros(B), lo=lay.lo, n=lay.n, acc_rows=lay.acc_rows,
            acc_pan=lay.acc_pan, frame=lay.frame, mass=sense.mass, filt_F=f["force_N"], filt_a=f["accel_ms2"],
            filt_d=f["frame_disp_m"], filt_v=f["frame_vel_ms"], filt_u=f["actuator_N"],
            noise_std=sensing.noise_std, noise_grp=sense.noise_grp, noise_idx=sense.noise_idx,
            speed_m_s=self._speed_m_s, speed_kmh=self._speed_kmh, t_now=np.zeros(B), start_m=float(env.start_m),
            offsets=sense.offsets, span_m=float(sensing.span_m), ft_hist=self._ft_hist, act_hist=self._act_hist,
            wire_up=np.zeros((B, 0)), wire_vel=np.zeros((B, 0)), code=sense.code, index=sense.index,
            scale=sensing.scale, low=sensing.low, high=sensing.high, x=np.zeros((B, n_p)),
            obs=np.zeros((B,) + self.single_observation_space.shape, dtype=np.float32), mean_F=np.zeros((B, n_p)),
            ok=np.zeros(B, dtype=bool), info=np.zeros((B, info_layout(n_p, env.n_collectors)[-1][2])),
            acc=np.zeros((B, 1, n_acc)), disp=np.zeros((B, 1, n_p)), vel=np.zeros((B, 1, n_p)),
            meas=np.zeros((B, 5, max(n_acc, n_p))), sin=np.zeros((B, n_p)), cos=np.zeros((B, n_p)))
        return self._bufs

    def _end_fused(self, rows, obs, rewards, truncated, infos) -> None:
        """The end of a fused step for the copies ``rows``, which completed it: its results read
        back from the buffers (``info`` from the one block the call wrote, copied once), the
        episodes that reached their last step ended."""
        S, B = self._bufs, self.num_envs
        n = rows.size
        sel = slice(None) if n == B else rows
        self._k[sel] += 1
        trunc = self._k[sel] >= self._n_steps[sel]
        truncated[sel] = trunc
        rewards[sel] = S.total[sel]
        obs[sel] = S.obs[sel]
        block = S.info.copy() if n == B else S.info[rows]  # (fresh arrays: the values are views of it)
        values = {}
        for key, j0, j1, shape in info_layout(self.n_pantographs, self.env.n_collectors):
            values[key] = block[:, j0] if not shape else block[:, j0:j1].reshape((n,) + shape)
            if key == "contact_force_N":  # (added up as numpy adds them, after it in the info)
                values["pantograph_force_N"] = values[key].sum(axis=2)
        self._put_values(infos, values, rows, copied=True)
        if trunc.any():
            self._end_episodes(rows, np.zeros(n, dtype=bool), trunc, infos)

    def _put_values(self, infos: dict, values: dict, rows: np.ndarray, copied: bool = False) -> None:
        """Per-copy ``values`` (arrays over ``rows``) into the vector ``infos`` with their masks
        (added to what an earlier part of the step put there); ``copied``: the values are this
        step's own arrays already (else copied: some are views of the copies' state)."""
        B = self.num_envs
        every = np.ones(B, dtype=bool) if rows.size == B else None
        for key, v in values.items():
            have = infos.get(key)
            if have is None and every is not None:
                infos[key], infos[f"_{key}"] = (v if copied else np.array(v)), every.copy()
                continue
            if have is None:
                have = infos[key] = np.zeros((B,) + v.shape[1:], dtype=v.dtype)
                infos[f"_{key}"] = np.zeros(B, dtype=bool)
            have[rows] = v
            infos[f"_{key}"][rows] = True

    def _end_episodes(self, rows, term, trunc, infos) -> None:
        """Stop the noise of the copies whose episodes ended; ``episode_metrics`` of those truncated."""
        env = self.env
        ended = term | trunc
        if not ended.any():
            return
        for b in rows[ended].tolist():
            self._noise.stop(b)
        for b in rows[trunc].tolist():
            n_b = int(self._n_rec[b])
            metrics = episode_metrics(self._rec_t[b, :n_b], self._rec_F[b, :n_b], self._rec_act[b, :n_b],
                                      float(self._speed_m_s[b]), env.start_m, env.offsets_m, env.section_m,
                                      env.scenario.band_hz)
            self._add_info(infos, {"episode_metrics": metrics}, b)

    def _end_numpy(self, a, rows, cmd, f_act, step0, out, z, obs, rewards, terminated, truncated, infos) -> None:
        """The end of a control step of the copies ``rows`` after the kernel (``out``), numpy over
        the copies (the compiled record, reward and observation where every copy completed its steps
        and the sums are exact); ``f_act`` (B, n_sub, n_p) the applied forces, ``step0`` and ``z``
        the copies' solver steps before the call and noise draws."""
        env, batch, B = self.env, self._batch, self.num_envs
        n_p, nc, n_sub, fmax = self.n_pantographs, env.n_collectors, env.n_substeps, env.actuator_params.max_force_N
        every = rows.size == B
        sel = slice(None) if every else rows  # (views where every copy steps)
        done_sub = out.done[sel]
        ok = done_sub == n_sub
        all_ok = bool(ok.all())
        full = rows if all_ok else rows[ok]
        failed = rows[~ok] if not all_ok else rows[:0]
        sensing, sense = env.sensing, self._sense
        i0 = self._n_rec[sel].copy()
        act = f_act[sel]
        fast = all_ok and self._compiled
        mine = slice(None) if all_ok else ok
        if fast:  # the record in one compiled pass
            lam, F = np.empty((rows.size, n_sub, self.n_coll)), np.empty((rows.size, n_sub, n_p))
            record(rows, step0, batch.dt_s, i0, out.lam_c, out.normal_y, self._flat, n_p, nc, f_act, self._rec_t,
                   self._rec_Fc, self._rec_F, self._rec_act, lam, F)
        else:
            lam = out.lam_c[sel] if self._flat else out.lam_c[sel] * out.normal_y[sel]  # (as Sensing.contact_force)
            t_sub = (step0[:, None] + np.arange(1, n_sub + 1)) * batch.dt_s
            F = lam.reshape(-1, n_sub, n_p, nc).sum(axis=3)  # (as the single environment's record)
            # the record, in bulk: rows i0 .. i0 + n_sub of each copy that completed its steps
            at = i0[:, None] + np.arange(n_sub)
            r_idx, a_idx = rows[mine][:, None], at[mine]
            self._rec_t[r_idx, a_idx] = t_sub[mine]
            self._rec_Fc[r_idx, a_idx] = lam[mine]
            self._rec_F[r_idx, a_idx] = F[mine]
            self._rec_act[r_idx, a_idx] = act[mine]
        for k in (np.flatnonzero(~ok).tolist() if not all_ok else ()):  # a failed copy: the steps it did
            b, d = int(rows[k]), int(done_sub[k])
            self._rec_t[b, i0[k]:i0[k] + d] = t_sub[k, :d]
            self._rec_Fc[b, i0[k]:i0[k] + d] = lam[k, :d]
            self._rec_F[b, i0[k]:i0[k] + d] = F[k, :d]
            self._rec_act[b, i0[k]:i0[k] + d] = act[k, :d]
        if sensing.filtering:
            for s_ in range(n_sub):
                go = rows[done_sub > s_]
                if go.size:
                    true = sense.sense(out.p[go, s_], out.pd[go, s_], out.pdd[go, s_],
                                       lam[done_sub > s_, s_], f_act[go, s_])
                    sense.filter_step(self._filt, true, go)
        self._n_rec[sel] = i0 + done_sub
        last = i0 + done_sub - 1
        # the true signals now: the last substep's (or, where a copy failed, its state as the step left it)
        if failed.size:
            P, PD, PDD = batch.state("p", rows), batch.state("pd", rows), batch.state("pdd", rows)
            last_Fc, last_act = self._rec_Fc[rows, last], self._rec_act[rows, last]
        else:
            P, PD, PDD = out.p[sel, -1], out.pd[sel, -1], out.pdd[sel, -1]
            last_Fc, last_act = lam[:, -1], act[:, -1]
        # every copy completed its steps, no low-pass: the end of the step in one compiled pass (below)
        compiled_end = fast and not sensing.filtering
        if not compiled_end:
            true = sense.sense(P, PD, PDD, last_Fc, last_act)
            if not sensing.filtering:
                for g in self._filt:
                    self._filt[g][sel] = true[g]
        self._k[sel] += 1
        k_now = self._k[sel]
        term = ~ok
        trunc = ok & (k_now >= self._n_steps[sel])
        terminated[sel], truncated[sel] = term, trunc
        # the reward
        terms = {name: np.zeros(rows.size) for name in REWARD_TERMS}
        if full.size:
            F_ok, Fc_ok, act_ok = (F, lam, act) if failed.size == 0 else (F[ok], lam[ok], act[ok])
            F_rew = F_ok
            if env.reward_cutoff_hz is not None:
                from scipy.signal import sosfilt

                F_rew, zi = sosfilt(env._reward_sos, F_ok, axis=1, zi=self._reward_zi[:, full])
                self._reward_zi[:, full] = zi
            if fast:
                w = env.reward_weights
                arr, total = np.empty((len(REWARD_TERMS), rows.size)), np.empty(rows.size)
                reward(np.ascontiguousarray(F_rew), F, lam, act, a[sel], self._prev[sel], self._target[sel],
                       w["force"], w["contact_loss"], w["effort"], w["rate"], w["force_hf"], w["contact_margin"],
                       SIGMA_SHARE, MARGIN_SHARE, float(fmax), arr, total)
                got = dict(zip(REWARD_TERMS, arr))
            else:
                got = reward_terms_batch(env.reward_weights, F_rew, Fc_ok, act_ok, fmax, a[full], self._prev[full],
                                         self._target[full], F_raw=F_ok)
            if all_ok:
                terms = got
            else:
                for name in REWARD_TERMS:
                    terms[name][ok] = got[name]
        for k in (np.flatnonzero(~ok).tolist() if not all_ok else ()):  # the single environment's arithmetic on a short record
            b, j0, j1 = int(rows[k]), int(i0[k]), int(i0[k] + done_sub[k])
            F_pan = self._rec_F[b, j0:j1]
            F_rew = F_pan
            if env.reward_cutoff_hz is not None and j1 > j0:
                from scipy.signal import sosfilt

                F_rew, self._reward_zi[:, b] = sosfilt(env._reward_sos, F_pan, axis=0, zi=self._reward_zi[:, b])
                F_rew = np.ascontiguousarray(F_rew)  # (as the single environment's)
            t_b = reward_terms(env.reward_weights, F_rew, self._rec_Fc[b, j0:j1], self._rec_act[b, j0:j1], fmax, a[b],
                               self._prev[b], float(self._target[b]), steps_left=int(self._n_steps[b] - self._k[b] + 1),
                               failed=True, raw_force_N=F_pan)
            for name in REWARD_TERMS:
                terms[name][k] = t_b[name]
        rewards[sel] = total if fast else total_reward_batch(terms)
        # noise, histories, observation
        t_now = batch.step[sel] * batch.dt_s  # (the stepper's t_s)
        n = rows.size
        if compiled_end:
            wire = self._wire(rows, t_now) if sensing.wire else (np.empty((n, 0)), np.empty((n, 0)))
            x = np.empty((n, n_p))
            lay, f = sense.layout, self._filt
            observe(rows, P, PD, PDD, last_Fc, last_act, a[sel], lay.lo, lay.n, lay.acc_rows, lay.acc_pan, lay.frame,
                    sense.mass, f["force_N"], f["accel_ms2"], f["frame_disp_m"], f["frame_vel_ms"], f["actuator_N"],
                    z, sensing.noise_std, sense.noise_grp, sense.noise_idx, self._speed_m_s, self._speed_kmh, t_now,
                    float(env.start_m), sense.offsets, float(sensing.span_m), self._ft_hist, self._act_hist, wire[0],
                    wire[1], sense.code, sense.index, sensing.scale, sensing.low, sensing.high, self._prev, x, obs)
            true = {"contact_N": last_Fc, "actuator_N": last_act}
        else:
            meas = sense.measure(self._filt, sel, z)
            self._prev[sel] = a[sel]
            if env.action_history_len:
                self._act_hist[sel, 1:] = self._act_hist[sel, :-1].copy()
                self._act_hist[sel, 0] = a[sel]
            x = np.stack(positions_m(self._speed_m_s[sel], t_now, env.start_m, env.offsets_m), axis=1)
            sin, cos = sense.span_phase(x)
            sig = {**meas, "speed_kmh": self._speed_kmh[sel, None], "span_sin": sin, "span_cos": cos,
                   "ft_hist": self._ft_hist[sel].reshape(n, -1), "act_hist": self._act_hist[sel].reshape(n, -1),
                   "contact_N": true["contact_N"]}
            if sensing.wire:
                sig["wire_uplift_m"], sig["wire_vel_ms"] = self._wire(rows, t_now)
            obs[sel] = sense.observation(sig)
            if env.history_len:
                self._ft_hist[sel, 1:] = self._ft_hist[sel, :-1].copy()
                self._ft_hist[sel, 0] = meas["force_N"]
        # info, vector format
        fc = true["contact_N"].reshape(n, n_p, nc)
        mean_F = np.empty((n, n_p))
        if full.size:  # each copy's steps added in order, as the single environment's
            part = mean_F if all_ok else np.empty((full.size, n_p))
            mean_over_steps(F if all_ok else F[ok], part)
            if not all_ok:
                mean_F[ok] = part
        for k in (np.flatnonzero(~ok).tolist() if not all_ok else ()):
            b, j0, j1 = int(rows[k]), int(i0[k]), int(i0[k] + done_sub[k])
            if j1 > j0:
                mean_over_steps(self._rec_F[b, j0:j1][None], mean_F[k:k + 1])
            else:
                mean_F[k] = self._rec_F[b, j1 - 1]
        values = {"t_s": t_now, "position_m": x, "contact_force_N": fc, "pantograph_force_N": fc.sum(axis=2),
                  "actuator_force_N": true["actuator_N"], "command_force_N": cmd[sel],
                  "mean_pantograph_force_N": mean_F, "target_force_N": self._target[sel],
                  "speed_kmh": self._speed_kmh[sel]}
        for name in REWARD_TERMS:
            values[f"reward_{name}"] = terms[name]
        self._put_values(infos, values, rows)
        for b in failed.tolist():
            self._add_info(infos, {"error": str(batch.error(b))}, b)
        self._end_episodes(rows, term, trunc, infos)

    def _wire(self, rows: np.ndarray, t_s: np.ndarray):
        """Contact-wire uplift and velocity under each collector of the copies (privileged mode)."""
        up = np.zeros((rows.size, self.n_coll))
        vel = np.zeros((rows.size, self.n_coll))
        for k, b in enumerate(rows.tolist()):
            batch = self._batch.batch_of(b)
            st = batch.proto
            sy, md = st.system, st.model
            q, qd = batch.states.q[b], batch.states.qd[b]
            j = 0
            for p in range(self.n_pantographs):
                for c in sy.collectors:
                    if c.pantograph != p:
                        continue
                    x = sy.start_positions_m[c.pantograph] + float(self._speed_m_s[b]) * float(t_s[k]) + c.offset_m
                    wp = sy.catenary.wire_point(x)
                    u_v, v_v = np.empty(len(wp.dofs_v)), np.empty(len(wp.dofs_v))
                    for i, d in enumerate(np.asarray(wp.dofs_v, dtype=int)):
                        na = st._dof_map.get(int(d))
                        if na is None:
                            u_v[i] = v_v[i] = np.nan
                            continue
                        w, m0 = md.row(*na)
                        u_v[i] = w @ q[m0:m0 + w.size]
                        v_v[i] = w @ qd[m0:m0 + w.size]
                    up[k, j], vel[k, j] = wp.weights_v @ u_v, wp.weights_v @ v_v
                    j += 1
        return up, vel

    # ------------------------------------------------------------------ the rest of the API
    def episode_irregularity(self, b: int):
        """The IrregularityParams of copy b's current (or just finished) episode."""
        return self._irregularity[b]

    @property
    def nbytes(self) -> int:
        """Bytes the copies hold: the batch (states, work, per-copy data) and the records."""
        total = self._batch.nbytes
        if self._rec_len:
            total += sum(a.nbytes for a in (self._rec_t, self._rec_F, self._rec_Fc, self._rec_act))
        return int(total)

    def _check_open(self) -> None:
        if self.closed:
            raise RuntimeError("the vector environment is closed")

    def close_extras(self, **kwargs) -> None:
        self._batch.close()
        self.env.close()

    def __getstate__(self):
        raise TypeError("PantographVectorEnv cannot be pickled (it holds a thread pool and the compiled batch); "
                        "pickle the arguments and make it again, or use gymnasium's SyncVectorEnv of the single "
                        "environment, which pickles")


class DoublePantographVectorEnv(PantographVectorEnv):
    """``num_envs`` copies of ``pcenv/DoublePantograph-v0``, stepped together (see PantographVectorEnv)."""

    ENV_CLASS = DoublePantographEnv


class PantographLiteVectorEnv(PantographVectorEnv):
    """``num_envs`` copies of ``pcenv/PantographLite-v0``, stepped together (see PantographVectorEnv)."""

    ENV_CLASS = PantographLiteEnv
