"""The ``pcenv`` command line."""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from pathlib import Path

from pcenv.errors import ConfigError, PcenvError

STAT_ROWS = [("mean_N", "mean (N)"), ("std_N", "standard deviation (N)"), ("stat_max_N", "statistical max (N)"),
             ("stat_min_N", "statistical min (N)"), ("max_N", "actual max (N)"), ("min_N", "actual min (N)"),
             ("loss_pct", "loss of contact (%)")]


def _ensure_out_dir(path: str) -> Path:
    from pcenv.io import ensure_writable_dir

    return ensure_writable_dir(path)


def format_summary(summary: dict) -> str:
    lines = [f"{summary['scenario']} at {summary['speed_kmh']:g} km/h, section {summary['section_m']} m, "
             f"band {summary['band_hz']} Hz"]
    for i, p in enumerate(summary["pantographs"]):
        heads = ["total"] + [f"strip {j}" for j in range(len(p["collectors"]))]
        lines.append(f"pantograph {i} ({p['name']})")
        lines.append(f"  {'contact force':<26}" + "".join(f"{h:>12}" for h in heads))
        for key, label in STAT_ROWS:
            vals = [p["total"][key]] + [c[key] for c in p["collectors"]]
            lines.append(f"  {label:<26}" + "".join(f"{v:>12.2f}" for v in vals))
        ay = p["accel_peak_g"]["y"]
        lines.append(f"  {'peak vertical accel (g)':<26}{ay:>12.2f}")
    lines.append(f"max uplift at supports in the section: {summary['uplift_max_mm']:.1f} mm")
    return "\n".join(lines)


def cmd_simulate(args) -> int:
    from pcenv.config import load_scenario
    from pcenv.simulation import simulate

    s = load_scenario(args.scenario, args.set)
    out = _ensure_out_dir(args.out or f"runs/{s.name}")
    result = simulate(s, progress=not args.quiet)
    result.write(out, args.format)
    result.plot(out / "contact_force.png")
    print(format_summary(result.summary()))
    print(f"wrote {out}/summary.json, timeseries.{args.format}, scenario.json, contact_force.png "
          f"({result.wall_s:.1f} s wall)")
    return 0


def cmd_validate(args) -> int:
    from pcenv.io import atomic_write_text
    from pcenv.validation import format_table, validate

    report = validate(args.speeds, args.set, progress=not args.quiet)
    print(format_table(report))
    if args.json:
        _ensure_out_dir(str(Path(args.json).parent or "."))
        atomic_write_text(args.json, json.dumps(report, indent=2))
    return 0


def cmd_demo(args) -> int:
    """Main job: simulate the EN 50318 case at 250 km/h and evaluate it against the standard."""
    from pcenv.config import load_scenario
    from pcenv.simulation import simulate
    from pcenv.validation import compare, format_table

    s = load_scenario("en50318", args.set)
    out = _ensure_out_dir(args.out)
    result = simulate(s, progress=not args.quiet)
    result.write(out)
    result.plot(out / "contact_force.png")
    summary = result.summary()
    print(format_summary(summary))
    key = f"{s.speed_kmh:g}"
    if key in ("250", "300"):
        print()
        print(format_table({"cases": {key: compare(summary, key)}}))
    print(f"\nwrote {out}/summary.json, timeseries.csv, contact_force.png")
    return 0


def cmd_elasticity(args) -> int:
    from pcenv.catenary import CatenaryModel
    from pcenv.catenary.analysis import elasticity
    from pcenv.config import load_catenary

    model = CatenaryModel(load_catenary(args.catenary, args.set))
    res = elasticity(model, force_N=args.force, span=args.span, points_per_span=args.points)
    print(f"static elasticity of {model.params.name} under {args.force:g} N (span {args.span if args.span is not None else model.params.n_spans // 2})")
    print(f"  {'x (m)':>9}{'mm/N':>9}")
    for x, e in zip(res.x_m, res.elasticity_mm_per_N):
        print(f"  {x:>9.2f}{e:>9.4f}")
    e = res.elasticity_mm_per_N
    print(f"  min {e.min():.4f}  max {e.max():.4f}  mean {e.mean():.4f} mm/N  uniformity {res.uniformity_pct:.1f} %")
    if args.plot:
        from pcenv.plotting import plot_elasticity

        plot_elasticity(res, args.plot)
        print(f"wrote {args.plot}")
    return 0


def cmd_statics(args) -> int:
    """Static state: contact-wire height along the line, dropper tensions, support loads."""
    from pcenv.catenary import CatenaryModel
    from pcenv.config import load_catenary

    model = CatenaryModel(load_catenary(args.catenary, args.set))
    st, geo = model.static, model.geo
    print(f"static state of {model.params.name}: weight carried {st.weight_N:.2f} N")
    print(f"  {'support':>8}{'x (m)':>9}{'steady arm (N)':>16}{'messenger support (N)':>23}")
    for k, x in enumerate(model.params.support_positions_m):
        print(f"  {k:>8}{x:>9.2f}{st.steady_arm_load_N[k]:>16.2f}{st.messenger_support_load_N[k]:>23.2f}")
    print(f"  sum of holding forces {st.steady_arm_load_N.sum() + st.messenger_support_load_N.sum():.2f} N "
          "(end entries are the pinned-end reactions)")
    print(f"  {'span':>6}{'dropper':>9}{'x (m)':>9}{'preload (N)':>13}{'length (m)':>12}{'hangs from':>12}")
    for j, d in enumerate(geo.droppers):
        if args.all or d.span == model.params.n_spans // 2:
            up = "stitch" if d.upper[0] == "sw" else "messenger"
            print(f"  {d.span:>6}{d.index:>9}{d.x_m:>9.2f}{st.dropper_preload_N[j]:>13.2f}"
                  f"{st.dropper_length_m[j]:>12.3f}{up:>12}")
    if not args.all:
        print("  (middle span shown; --all lists every dropper)")
    if args.csv:
        import pandas as pd

        from pcenv.io import atomic_write_text

        df = pd.DataFrame({"x_m": geo.x_m, "contact_wire_height_m": st.cw_height_m,
                           "design_height_m": geo.design_height_m(geo.x_m), "stagger_m": geo.stagger_m(geo.x_m)})
        atomic_write_text(args.csv, df.to_csv(index=False, float_format="%.9g"))
        print(f"wrote {args.csv} (contact-wire height at every node)")
    return 0


def _strip_modes(args) -> int:
    """Flexible modes of a hybrid pantograph's collector strip (on its suspension, pan-head held)."""
    from pcenv.config import load_pantograph
    from pcenv.config.schema import HybridPantographParams
    from pcenv.pantograph.strip import TABLE2_HZ, plot_strip_modes, strip_modes

    p = load_pantograph(args.pantograph, args.set)
    if not isinstance(p, HybridPantographParams):
        raise ConfigError("--pantograph", args.pantograph,
                          f"is a {p.kind} pantograph; strip modes exist for kind 'hybrid' only")
    freqs, _, descriptions = strip_modes(p.strip, args.n if args.n != 20 else 5)
    print(f"flexible modes of the collector strip of {p.name} (on its suspension, pan-head held)")
    print(f"  {'mode':>5}{'f (Hz)':>10}{'seed Table 2':>14}  shape")
    for k, (f, d) in enumerate(zip(freqs, descriptions)):
        ref = f"{TABLE2_HZ[k]:.2f}" if k < len(TABLE2_HZ) else ""
        print(f"  {k + 1:>5}{f:>10.2f}{ref:>14}  {d}")
    if args.json:
        from pcenv.io import atomic_write_text

        atomic_write_text(args.json, json.dumps({"frequencies_hz": [float(f) for f in freqs]}))
    if args.plot:
        plot_strip_modes(p.strip, args.plot, len(freqs))
        print(f"wrote {args.plot}")
    return 0


def cmd_modes(args) -> int:
    from pcenv.catenary import CatenaryModel
    from pcenv.catenary.analysis import modes
    from pcenv.config import load_catenary

    if args.pantograph is not None:
        return _strip_modes(args)
    if args.catenary is None:
        raise ConfigError("CATENARY", None, "name a catenary, or a pantograph with --pantograph NAME")
    model = CatenaryModel(load_catenary(args.catenary, args.set))
    if args.n < 1 or args.n > model.n_dof - 2:
        raise ConfigError("-n", args.n, f"must be between 1 and {model.n_dof - 2}")
    res = modes(model, args.n)
    print(f"modes of {model.params.name} ({model.n_dof} DOFs)")
    print(f"  {'mode':>5}{'f (Hz)':>10}")
    for k, f in enumerate(res.frequencies_hz, 1):
        print(f"  {k:>5}{f:>10.4f}")
    if args.json:
        from pcenv.io import atomic_write_text

        atomic_write_text(args.json, json.dumps({"frequencies_hz": [float(f) for f in res.frequencies_hz]}))
    if args.plot:
        from pcenv.plotting import plot_modes

        plot_modes(model, res, args.plot)
        print(f"wrote {args.plot}")
    return 0


def cmd_benchmark(args) -> int:
    from pcenv.benchmark import benchmark, format_table
    from pcenv.io import atomic_write_text

    if args.batched:
        return _benchmark_batched(args)
    report = benchmark(quick=args.quick, with_envs=not args.no_envs, with_spans=args.spans,
                       reference_sim_s=args.reference_sim_s,
                       progress=None if args.quiet else (lambda r: print(f"  done: {r.get('case')} "
                                                                         f"{r.get('solver', 'modal')}", flush=True)))
    print(format_table(report))
    if args.json:
        atomic_write_text(args.json, json.dumps(report, indent=2))
    return 0


def _batched_ids(args) -> tuple:
    """The ids of ``--env`` (default: all three), each checked."""
    from pcenv.envs.vector_benchmark import IDS

    ids = IDS if args.env is None else tuple(args.env)
    bad = [i for i in ids if i not in IDS]
    if bad:
        raise ConfigError("--env", bad[0], f"must be one of {list(IDS)}")
    return ids


def _benchmark_batched(args) -> int:
    """``pcenv benchmark --batched``: the vector environments against copies and threads."""
    from pcenv.benchmark import env_rates
    from pcenv.envs.vector_benchmark import batched_rates, format_batched
    from pcenv.io import atomic_write_text

    lists = {}
    for name, text in (("--sizes", args.sizes), ("--threads", args.threads)):
        try:
            lists[name] = [int(x) for x in text.split(",")]
        except ValueError:
            lists[name] = []
        if not lists[name] or min(lists[name]) < 1:
            raise ConfigError(name, text, "must be a comma-separated list of integers >= 1")
    sizes, threads = lists["--sizes"], lists["--threads"]
    if args.rounds is not None and not args.targets:
        raise ConfigError("--rounds", args.rounds, "is used by --targets only")
    if args.targets:
        return _benchmark_targets(args)
    ids = _batched_ids(args)  # (checked before the single environments are timed)
    single = {e["id"]: e["steps_per_s"] for e in env_rates(args.quick) if e["id"] in ids}
    rows = batched_rates(ids, sizes, threads, args.quick,
                         progress=None if args.quiet else (lambda r: print(
                             f"  done: {r['id']} N={r['n_envs']} threads={r['threads']}: "
                             f"{r['env_steps_per_s']:,.0f} steps/s", flush=True)))
    print(format_batched(rows, single))
    if args.json:
        atomic_write_text(args.json, json.dumps({"single_steps_per_s": single, "batched": rows}, indent=2))
    return 0


def _benchmark_targets(args) -> int:
    """``pcenv benchmark --batched --targets``: the two ratios of the batched-environment issue."""
    from pcenv.envs.vector_benchmark import TARGET_ROUNDS, format_targets, target_ratios
    from pcenv.io import atomic_write_text

    rounds = TARGET_ROUNDS if args.rounds is None else args.rounds
    if isinstance(rounds, bool) or rounds < 1:
        raise ConfigError("--rounds", rounds, "must be an integer >= 1")
    ids = _batched_ids(args)
    rows = []
    for env_id in ids:
        rows.append(target_ratios(env_id, rounds=rounds, quick=args.quick))
        if not args.quiet:
            r = rows[-1]
            print(f"  done: {env_id}: env / kernel {r['env_over_kernel_1t']:.3f}, two threads / one "
                  f"{r['two_over_one']:.3f}", flush=True)
    print(format_targets(rows))
    if args.json:
        atomic_write_text(args.json, json.dumps({"targets": rows}, indent=2))
    return 0


def cmd_reproduce(args) -> int:
    """Reproduce the seed paper's findings: every case of every study, then figures and report.md."""
    from pcenv.reproduce.runner import reproduce

    out = _ensure_out_dir(args.out)
    argv = ["pcenv reproduce"] + (["--quick"] if args.quick else []) + [f"--set {o}" for o in args.set]
    outcome = reproduce(out, quick=args.quick, jobs=args.jobs, overrides=args.set, studies=args.study or None,
                        fmt=args.format, progress=not args.quiet, log=None if args.quiet else print,
                        command=" ".join(argv))
    for f in outcome.findings:
        verdict = {True: "holds", False: "does not hold", None: "not run"}[f.holds]
        print(f"{f.number}. {f.title}: {f.ours} [{verdict}]")
    print(f"wrote {outcome.report} ({outcome.n_cases} cases, {outcome.n_skipped} stored already, "
          f"{outcome.n_run} runs, {outcome.wall_s:.0f} s wall)")
    for cid, msg in outcome.failures:
        print(f"pcenv reproduce: case {cid} failed: {msg}", file=sys.stderr)
    return 1 if outcome.failures else 0


def cmd_sweep(args) -> int:
    """Every combination of a grid over a scenario, into one results table and plots."""
    from pcenv.sweep import SweepInterrupted, sweep

    try:  # (the folder is made once the grid and every case are checked)
        o = sweep(args.scenario, args.grid, args.out, overrides=args.set, repeats=args.repeats, backend=args.backend,
                  jobs=args.jobs, progress=not args.quiet, log=None if args.quiet else print, address=args.address)
    except SweepInterrupted as exc:
        print(f"pcenv sweep: {exc}", file=sys.stderr)
        return 130
    print(f"wrote {o.out / 'results.csv'} and results.parquet ({o.n_cases} cases, {o.n_skipped} stored already, "
          f"{o.n_run} run, {len(o.failures)} failed; {o.wall_s:.0f} s wall)"
          + (f"; plots in {o.out / 'plots'}" if o.plots else ""))
    for cid, msg in o.failures:
        print(f"pcenv sweep: case {cid} failed: {msg}", file=sys.stderr)
    return 1 if o.failures else 0


def cmd_train(args) -> int:
    """Train PPO, SAC or TD3 from agents/hyperparams (torch and stable-baselines3 load here only)."""
    import shlex

    try:
        from agents.train import train
    except ImportError as exc:
        raise PcenvError(f"pcenv train needs the rl extra (pip install -e '.[rl]'): {exc}") from None
    command = shlex.join(["pcenv", *sys.argv[1:]]) if Path(sys.argv[0]).name in ("pcenv", "cli.py") else None
    if args.algo == "rllib-ppo":
        if args.seeds is not None or args.resume is not None:
            raise ConfigError("--algo", "rllib-ppo", "takes one --seed (no --seeds, no --resume)")
        from agents.rllib import train_rllib

        run = train_rllib(args.env, seed=args.seed, overrides=args.set, out_dir=args.out,
                          n_timesteps=args.n_timesteps, quiet=args.quiet, command=command)
        print(f"wrote {run} (checkpoint/, pcenv_rllib.json, progress.csv); score it with pcenv evaluate "
              f"--controller {run}")
        return 0
    if args.seeds is not None:
        if args.resume is not None:
            raise ConfigError("--seeds", args.seeds, "cannot be combined with --resume (resume each seed's run folder)")
        from agents.seeds import train_seeds

        r = train_seeds(args.algo, args.env, args.seeds, overrides=args.set, out_dir=args.out,
                        n_timesteps=args.n_timesteps, backend=args.backend, jobs=args.jobs, address=args.address,
                        hyperparams_file=args.hyperparams, quiet=args.quiet, command=command)
        print(f"wrote {len(r.runs)} runs, {r.out / 'evaluation.json'} and evaluation.md ({r.wall_s:.0f} s wall)")
        return 0
    if args.backend != "local" or args.address is not None:
        raise ConfigError("--backend", args.backend, "applies to several seeds: give --seeds 0,1,2")
    train(args.algo, args.env, seed=args.seed, overrides=args.set, out_dir=args.out, resume=args.resume,
          n_timesteps=args.n_timesteps, quiet=args.quiet, hyperparams_file=args.hyperparams, command=command)
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pcenv", description="Pantograph-catenary dynamics and RL environments")
    p.add_argument("--debug", action="store_true", help="show full tracebacks")
    sub = p.add_subparsers(dest="command", required=True)

    def add_set(sp):
        sp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override any field, e.g. --set speed_kmh=300 (repeatable)")

    sp = sub.add_parser("simulate", help="run a scenario and write its results")
    sp.add_argument("scenario", help="bundled scenario name or YAML path")
    add_set(sp)
    sp.add_argument("--out", help="output folder (default runs/<scenario>)")
    sp.add_argument("--format", choices=["csv", "parquet"], default="csv")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.set_defaults(func=cmd_simulate)

    sp = sub.add_parser("validate", help="EN 50318 reference case against the standard's ranges")
    sp.add_argument("--json", help="write the comparison as JSON")
    sp.add_argument("--speeds", nargs="+", default=["250", "300"], choices=["250", "300"])
    add_set(sp)
    sp.add_argument("--quiet", action="store_true")
    sp.set_defaults(func=cmd_validate)

    sp = sub.add_parser("demo", help="simulate the EN 50318 case and evaluate it (the main job)")
    sp.add_argument("--out", default="runs/demo")
    add_set(sp)
    sp.add_argument("--quiet", action="store_true")
    sp.set_defaults(func=cmd_demo)

    sp = sub.add_parser("benchmark", help="real-time factor of the solvers on the reference cases")
    sp.add_argument("--json", help="write the figures as JSON")
    sp.add_argument("--quick", action="store_true", help="short runs on a coarse mesh")
    sp.add_argument("--no-envs", action="store_true", help="skip the environments' steps per second")
    sp.add_argument("--spans", action="store_true", help="also the modal solver on 5, 10, 20 and 40 spans")
    sp.add_argument("--reference-sim-s", type=float, default=1.0,
                    help="simulated seconds timed for the (slow) reference solver (default 1)")
    sp.add_argument("--batched", action="store_true",
                    help="the native vector environments instead: steps per second against copies and threads, "
                         "beside the kernel alone")
    sp.add_argument("--sizes", default="1,4,16,64,256", help="copies per vector environment (--batched)")
    sp.add_argument("--threads", default="1,2", help="threads to step them on (--batched)")
    sp.add_argument("--env", action="append", help="an id to time (--batched; repeatable; default all three)")
    sp.add_argument("--targets", action="store_true",
                    help="with --batched: the batched-environment targets at N = 64 only (env / kernel on one "
                         "thread, two threads / one), each the median over --rounds paired rounds")
    sp.add_argument("--rounds", type=int, default=None,
                    help="rounds of --targets (default 7); each times env and kernel on one thread and on two")
    sp.add_argument("--quiet", action="store_true", help="no progress lines")
    sp.set_defaults(func=cmd_benchmark)

    sp = sub.add_parser("elasticity", help="static elasticity along a span")
    sp.add_argument("catenary", help="bundled catenary name or YAML path")
    add_set(sp)
    sp.add_argument("--force", type=float, default=100.0, help="upward test force in N (default 100)")
    sp.add_argument("--span", type=int, default=None, help="span index (default the middle span)")
    sp.add_argument("--points", type=int, default=21, help="points along the span")
    sp.add_argument("--plot", help="write a PNG plot")
    sp.set_defaults(func=cmd_elasticity)

    sp = sub.add_parser("statics", help="static state: wire height, dropper tensions, support loads")
    sp.add_argument("catenary", help="bundled catenary name or YAML path")
    add_set(sp)
    sp.add_argument("--all", action="store_true", help="list every dropper, not only the middle span's")
    sp.add_argument("--csv", help="write the contact-wire height at every node as CSV")
    sp.set_defaults(func=cmd_statics)

    sp = sub.add_parser("modes", help="natural frequencies and mode shapes")
    sp.add_argument("catenary", nargs="?", help="bundled catenary name or YAML path")
    add_set(sp)
    sp.add_argument("--pantograph", help="a hybrid pantograph: its strip's flexible modes instead")
    sp.add_argument("-n", type=int, default=20, help="number of modes (default 20; 5 for a strip)")
    sp.add_argument("--plot", help="write a PNG of the contact-wire mode shapes")
    sp.add_argument("--json", help="write {'frequencies_hz': [...]}")
    sp.set_defaults(func=cmd_modes)

    sp = sub.add_parser("reproduce", help="reproduce the seed paper's findings: studies, figures, report.md")
    sp.add_argument("--out", default="runs/reproduce", help="output folder (default runs/reproduce)")
    sp.add_argument("--quick", action="store_true", help="coarse mesh and step: a few minutes on 2 cores")
    sp.add_argument("--jobs", type=int, default=None, help="worker processes (default min(2, cores))")
    add_set(sp)
    sp.add_argument("--study", action="append", default=[], metavar="NAME",
                    help="run only this study (bundled name or .yaml; repeatable; default: every bundled study)")
    sp.add_argument("--format", choices=["npz", "csv"], default="npz", help="time-series format of the case files")
    sp.add_argument("--quiet", action="store_true", help="no progress bar or log")
    sp.set_defaults(func=cmd_reproduce)

    sp = sub.add_parser("sweep", help="every combination of a grid over a scenario: one results table (CSV, "
                        "Parquet) and plots")
    sp.add_argument("scenario", help="bundled scenario name or YAML path")
    sp.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...|KEY=START:STOP:STEP",
                    help="one axis: a scenario key and its values, or a range with its stop included "
                         "(repeatable; the product of the axes is run)")
    add_set(sp)
    sp.add_argument("--repeats", type=int, default=1,
                    help="runs per combination, the random irregularities' seeds plus 0, 1, ... (default 1)")
    sp.add_argument("--backend", default="local",
                    help="local: worker processes on this machine (default); ray: Ray tasks (pip install 'pcenv[ray]')")
    sp.add_argument("--address", default=None,
                    help="with --backend ray: the Ray cluster to join (default: start a local Ray of --jobs CPUs)")
    sp.add_argument("--jobs", type=int, default=None, help="worker processes (default min(2, cores))")
    sp.add_argument("--out", default="runs/sweep", help="output folder (default runs/sweep); a re-run resumes it")
    sp.add_argument("--quiet", action="store_true", help="no progress bar or log")
    sp.set_defaults(func=cmd_sweep)

    sp = sub.add_parser("train", help="train PPO, SAC or TD3 on an environment (agents/hyperparams, docs/agents.md)")
    sp.add_argument("--algo", choices=["ppo", "sac", "td3", "rllib-ppo"],
                    help="algorithm (required unless --resume); rllib-ppo: Ray RLlib's PPO (agents/rllib.py)")
    sp.add_argument("--env", help="Gymnasium id, e.g. pcenv/Pantograph-v0 (required unless --resume)")
    sp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    sp.add_argument("--seeds", default=None, metavar="0,1,2",
                    help="one run per seed (OUT/seed<N>), then their evaluation table (OUT/evaluation.json, .md)")
    sp.add_argument("--backend", default="local",
                    help="with --seeds: local (one after another, default) or ray (Ray Tune trials side by side)")
    sp.add_argument("--address", default=None, help="with --backend ray: the Ray cluster to join")
    sp.add_argument("--jobs", type=int, default=None,
                    help="with --backend ray: CPUs of the local Ray (default one per seed)")
    sp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a hyperparameter by dotted key, e.g. --set env_kwargs.speed_kmh=300 (repeatable)")
    sp.add_argument("--out", help="run folder (default runs/train/<algo>-<env>-seed<N>-<timestamp>)")
    sp.add_argument("--resume", metavar="RUN_DIR_OR_CHECKPOINT",
                    help="continue a run from its latest checkpoint (or the one named), in its folder")
    sp.add_argument("--n-timesteps", type=int, default=None, help="total environment steps (replaces n_timesteps)")
    sp.add_argument("--hyperparams", metavar="FILE", help="YAML file instead of agents/hyperparams/<algo>.yml")
    sp.add_argument("--quiet", action="store_true", help="no progress bar or log")
    sp.set_defaults(func=cmd_train)

    from pcenv.evaluation.commands import add_parsers as add_evaluation_parsers

    add_evaluation_parsers(sub)
    return p


def _terminate(signum, frame):
    # SIGTERM unwinds like Ctrl-C, so half-written temporary files are removed on the way out.
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    import signal

    parser = build_parser()
    args = parser.parse_args(argv)
    if argv is None:  # a real process, not a call from Python code
        signal.signal(signal.SIGTERM, _terminate)
    from pcenv.notice import LOGGER

    level, quiet_env = LOGGER.level, os.environ.get("PCENV_QUIET")
    if getattr(args, "quiet", False):  # no first-run notices either, in worker processes too (pcenv/notice.py)
        LOGGER.setLevel(logging.WARNING)
        os.environ["PCENV_QUIET"] = "1"
    try:
        return args.func(args)
    except PcenvError as exc:
        if args.debug:
            raise
        print(f"pcenv {args.command}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ConfigError) else 1
    except KeyboardInterrupt:
        print(f"pcenv {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        LOGGER.setLevel(level)
        if quiet_env is None:
            os.environ.pop("PCENV_QUIET", None)
        else:
            os.environ["PCENV_QUIET"] = quiet_env


if __name__ == "__main__":
    sys.exit(main())
