"""Class docstrings of the environments, in Gymnasium's sections, built from one template."""

from __future__ import annotations

import inspect

from pcenv.envs.observation import observation_entries, observation_table

ARGUMENTS = {
    "catenary": "bundled catenary (`seed`, `en50318`, `cn350`), a .yaml path or a dict",
    "pantograph_model": "`lumped` (DSA380 3-mass; EN 50318 2-mass on `en50318`), `rigid` (two rigid strips "
                        "on the DSA380 frame) or `hybrid` (two flexible strips on the DSA380 frame; ValueError "
                        "where that model is missing)",
    "speed_kmh": "train speed (km/h), or a (lo, hi) range sampled uniformly per episode",
    "speed_weights": "None (uniform draws), or relative weights of equal bins of the speed_kmh range: "
                     "e.g. [1, 2, 2, 1, 1, 2] over (250, 400) draws 275-325 and 375-400 km/h twice as often (no effect on a single speed, as in evaluation)",
    "n_pantographs": "pantographs on the train (one action each)",
    "spacing_m": "distance between neighbouring pantographs (m)",
    "n_spans": "spans of the line; None: the catenary's own (an override `catenary.n_spans=...` still wins)",
    "start_m": "leading pantograph's position at t = 0 (m); None: per line (see docs/environments.md)",
    "section_m": "(start, end) evaluation section every pantograph covers (m); None: per line",
    "control_dt_s": "control period (s), a whole multiple of dt_s",
    "dt_s": "solver time step (s); 1 ms is the modal solver's own step (its modes stepped in closed form)",
    "element_length_m": "catenary element length (m)",
    "hht_alpha": "HHT-alpha numerical damping, in [-1/3, 0]",
    "defects": "contact-wire height defects: dicts {height_error_m, span, dropper} or {height_error_m, "
               "position_m, length_m} (scenario `irregularity.defects`), fixed for every episode",
    "surface_irregularity": "None, or a dict of random running-surface irregularities drawn anew every episode "
                            "(see docs/environments.md): profile_rms_m, profile_wavelength_m=(1.0, 50.0), "
                            "profile_exponent=2.0, n_bumps, bump_height_m, bump_length_m=1.0, "
                            "bump_sign='random'; each a number or a (lo, hi) range (not the band)",
    "uplift_scale": "factor on the static plus aerodynamic uplift, or a (lo, hi) range sampled per episode",
    "tension_scale": "factor on the contact-wire tension, or a (lo, hi) range sampled per episode (each new "
                     "value builds a catenary: about 0.5 s on en50318, 1 s on seed)",
    "tension_scale_levels": "None, or round sampled tension scales to this many evenly spaced levels (so at "
                            "most that many catenaries are built)",
    "sensor_noise_std": "Gaussian noise std per sensor group, dict over force_N (N), accel_ms2 (m/s^2), "
                        "frame_disp_m (m), frame_vel_ms (m/s), actuator_N (N); defaults 2, 2, 5e-4, 5e-3, 1",
    "sensor_noise_scale": "factor on every noise std (0: noise-free)",
    "sensor_cutoff_hz": "first-order low-pass cutoff per sensor group (Hz), None: flat (the default)",
    "history_len": "past control steps of measured F_t in the observation",
    "action_history_len": "past actions in the observation",
    "actuator": "dict or ActuatorParams: max_force_N=150 (saturation and action scale), lag_s=0.005, "
                "delay_s=0.005 (whole solver steps), rate_limit_N_s=None, location='frame' or 'head'",
    "reward_weights": "dict of weights for force (1), contact_loss (10), effort (0.01), rate (0.05), failure (1), "
                      "force_hf (0), contact_margin (0)",
    "target_force_N": "target mean contact force (N); None: EN 50367 F_m = 0.00097 v^2 + 70 N",
    "reward_cutoff_hz": "None (the force term uses the raw solver-rate force) or the cutoff (Hz) of a causal "
                        "2nd-order Butterworth low-pass applied to it first (e.g. 20, the EN 50367 band)",
    "observation": "`measured` or `privileged` (adds true contact forces, wire uplift and velocity)",
    "overrides": "list of scenario overrides \"dotted.key=value\" applied last (speed_kmh, end_m and "
                 "pantograph_offsets_m have their own arguments)",
    "max_cached_systems": "coupled systems kept per environment (one per tension scale)",
    "stepper_factory": "None (the solver of `solver.kind`: modal unless an override names another) or factory(system, dt_s, hht_alpha) -> stepper "
                       "(pcenv.envs.stepper)",
    "render_mode": "None, `rgb_array` or `human`",
}

DESCRIPTIONS = {
    "pcenv/Pantograph-v0": (
        "One pantograph runs under the seed paper's 3D stitched catenary (10 x 50 m spans, stagger "
        "+/-300 mm) at 350 km/h. An actuator adds a vertical force to the pantograph; the goal is a "
        "contact force close to the EN 50367 target with little variation and no contact loss. The "
        "default pantograph is the flexible two-strip pan-head (`hybrid`); `pantograph_model='rigid'` "
        "gives rigid strips, `'lumped'` the DSA380 3-mass model."),
    "pcenv/DoublePantograph-v0": (
        "Two pantographs 200 m apart on the seed catenary lengthened to 17 spans (850 m) at 350 km/h, "
        "one action each. The trailing pantograph meets the wave the leading one leaves in the wire. "
        "Both are judged on the six spans 300-600 m (the seed paper's Fig. 16 study, "
        "configs/studies/seed-double.yaml); `n_spans=10` gives the paper's 500 m line and its one-span "
        "section 240-295 m."),
    "pcenv/PantographLite-v0": (
        "The EN 50318 reference case for quick experiments: the planar 10 x 60 m catenary with the "
        "2-mass reference pantograph at 250 km/h."),
}

TEMPLATE = """{title}: active pantograph control on the pcenv catenary simulator.

## Description

{description}

The physics is the validated pcenv model (finite-element catenary, tension-only droppers, penalty
contact, exact active sets), run at 0.5 m elements and dt 1 ms by default (the bundled scenarios
use 0.25 m; 0.5 m agrees within 0.3 % in contact-force standard deviation on en50318). The solver
is the modal one (catenary modes to 250 Hz stepped in closed form, plus residual flexibility;
pantographs by HHT-alpha), agreeing with the full-model reference integrator at 0.5 ms within
0.5 % in the contact-force statistics (docs/benchmarks.md);
`overrides=["solver.kind=reference"]` (or `stepper_factory=pcenv.envs.stepper.reference_stepper`)
selects the reference integrator (use `dt_s=0.0005` with it); other `solver.*` overrides (the
modal cut-off, the dropper window, ...) apply as in `pcenv simulate`.

## Action Space

`Box(-1, 1, (n_pantographs,), float32)`: the force command of each pantograph's actuator as a share
of `actuator.max_force_N` (150 N), + up; 0 is the passive pantograph. Out-of-range values are
clipped to [-1, 1]; NaN, inf, a wrong shape or a non-numeric entry (bool, complex, string, None)
raise ValueError. The actuator delays the command (5 ms), lags it (first order, 5 ms), optionally
limits its rate and saturates it, and applies it at the frame (the uplift DOFs; `location='head'`:
split over the collector strips).

## Observation Space

`Box(float32)`, one block per pantograph (pantograph p's entries are named `p<p>.*`; block layout
below for pantograph 0 with the default history lengths), each entry the physical value divided
by its scale and clipped to its bounds. Sensor entries (F_t, a_strip, frame, actuator) carry
Gaussian noise and an optional first-order low-pass; the rest are exact. The contact force is not
measured: F_t = F_c - M_t a_strip is. `privileged` entries only with `observation='privileged'`.
`env.unwrapped.observation_names` lists every entry.

{table}

## Rewards

Per control step, minus: `force`, the squared deviation of each pantograph's contact force from
the target F_m (EN 50367: 0.00097 v^2 + 70 N) normalised by 0.3 F_m, averaged over the step's
solver steps (raw force, or low-passed causally with `reward_cutoff_hz`); `contact_loss`, the
share of solver-step collector samples with zero contact force;
`effort`, (F_act / F_max)^2; `rate`, the squared change of the action; `failure`, the control
steps left (this one included) when the solver fails; `force_hf` (weight 0 unless given), the
squared part of the force that `reward_cutoff_hz`'s low-pass took out; `contact_margin` (weight 0
unless given), the squared shortfall of each collector's raw force below half its share of F_m,
relative to that floor. Each term is
`info["reward_<name>"]`; they sum to the reward.

## Starting State

The static equilibrium of catenary and pantograph(s) at t = 0, the leading pantograph at
`start_m`, actuator force zero. Per episode, speed, uplift scale and tension scale are drawn
from their ranges with the env's `np_random` (fixed values draw nothing), then, with
`surface_irregularity`, the seed of the episode's running-surface irregularity (a random profile
and bumps; `info["irregularity_seed"]`); `reset(options=...)` may set `speed_kmh`, `uplift_scale`,
`tension_scale` and `irregularity_seed` directly.

## Episode End

Truncation when the last pantograph leaves the evaluation section (one pass at the episode's
speed, `info["n_steps"]` control steps); then `info["episode_metrics"]` holds the EN 50367
statistics of the 0-20 Hz filtered solver-rate contact force over the section per pantograph
(mean_N, std_N, stat_max_N, stat_min_N, max_N, min_N, loss_pct) and actuator_rms_N.
Termination only when the solver fails (`info["error"]`); the observation is then that of the
last good state.

## Arguments

{arguments}

## Version History

- v0: initial version (default pantograph `hybrid`, `rigid` and `lumped` as options; the modal
  solver by default since it landed, the reference one through `stepper_factory`).
- v0, later: `surface_irregularity` (random running surface per episode) and `n_spans`;
  DoublePantograph-v0 runs on 17 spans (section 300-600 m) instead of 10 (240-295 m): its
  episodes and figures differ from before (`n_spans=10` gives the old line and layout).
"""

SECTIONS = ("Description", "Action Space", "Observation Space", "Rewards", "Starting State", "Episode End",
            "Arguments", "Version History")


def argument_table(*classes) -> str:
    """The argument table of docs/environments.md: one row per argument, one default column per
    class (classes[0] holds every argument)."""
    sig = inspect.signature(classes[0].__init__)
    defaults = {k: p.default for k, p in sig.parameters.items() if k != "self"}
    head = "| argument | " + " | ".join(c._TITLE.split("/")[1] for c in classes) + " | meaning |"
    rows = [head, "|" + "---|" * (len(classes) + 2)]
    for k in defaults:
        vals = [repr({**defaults, **c._DEFAULTS}[k]) for c in classes]
        rows.append(f"| `{k}` | " + " | ".join(f"`{v}`" for v in vals) + f" | {ARGUMENTS[k]} |")
    return "\n".join(rows)


def document(*classes) -> None:
    """Set the docstring of each environment class from the template and its defaults."""
    base = classes[0]
    sig = inspect.signature(base.__init__)
    for cls in classes:
        defaults = {k: p.default for k, p in sig.parameters.items() if k != "self"}
        defaults.update(cls._DEFAULTS)
        n_coll = 2 if defaults["pantograph_model"] in ("rigid", "hybrid") else 1
        entries = observation_entries(1, n_coll, defaults["history_len"], defaults["action_history_len"], 150.0,
                                      privileged=True)
        table = observation_table(entries)
        for e in entries:
            if e.name.split(".")[1].startswith(("F_c", "wire_")):
                table = table.replace(f"| {e.meaning} |", f"| (privileged) {e.meaning} |")
        args = "\n".join(f"- `{k}={defaults[k]!r}`: {ARGUMENTS[k]}" for k in defaults)
        cls.__doc__ = TEMPLATE.format(title=cls._TITLE, description=DESCRIPTIONS[cls._TITLE], table=table,
                                      arguments=args)
