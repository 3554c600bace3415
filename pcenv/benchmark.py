"""``pcenv benchmark``: simulated seconds per wall second of both solvers on the reference cases.

Every (case, solver) runs in its own fresh process, one after the other, so that its peak
memory is its own and no run slows another. In each, the solver is set up and warmed up
(a short run: the compiled kernels load, the caches fill) before the timed runs (the fastest of
a few repeats is kept). The modal solver's set-up is measured twice: from an empty modal cache
(``cold_start_s``, in a private cache folder; the compiled kernels are already on disk) and from
a warm one (``warm_start_s``). The reference solver is timed over ``reference_sim_s`` simulated seconds
(its cost per step is steady), the modal one over the whole run.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import resource
import tempfile
import time

from pcenv.config import load_scenario

# (case name, scenario, overrides); --quick shortens the runs and coarsens the mesh. The first two
# run each solver at its own step (the bundled solver.dt_s: null): the modal solver at 1 ms, the
# reference at 0.5 ms (agreement: docs/benchmarks.md); the "-0.5ms" rows run the modal solver at
# the reference's step, for the ratio at equal steps.
CASES = [
    ("en50318-300", "en50318", ["speed_kmh=300"], ("modal", "reference")),
    ("seed-350-hybrid", "seed-350-hybrid", [], ("modal", "reference")),
    ("en50318-300-0.5ms", "en50318", ["speed_kmh=300", "solver.dt_s=0.0005"], ("modal",)),
    ("seed-350-hybrid-0.5ms", "seed-350-hybrid", ["solver.dt_s=0.0005"], ("modal",)),
]
# each timed run is repeated and the fastest kept (a busy machine only ever slows a run down); the
# modal runs last a fraction of a second, the reference's several seconds
MODAL_REPEATS, REFERENCE_REPEATS = 5, 2
QUICK = ["catenary.mesh.element_length_m=0.5", "solver.dt_s=0.001", "end_m=200", "section_m=[100, 180]"]
SPANS = (5, 10, 20, 40)


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux reports KiB


def _fastest(reset, run, repeats: int) -> float:
    """Wall seconds of the fastest of ``repeats`` runs, each from ``reset()``."""
    wall = math.inf
    for _ in range(repeats):
        reset()
        t0 = time.perf_counter()
        run()
        wall = min(wall, time.perf_counter() - t0)
    return wall


def _run_one(name: str, scenario: str, overrides: list[str], solver: str, reference_sim_s: float,
             cache_dir: str | None, queue) -> None:
    """Child process: set up, warm up, time; puts a result dict (or an error string) on the queue."""
    try:
        if cache_dir:
            os.environ["PCENV_CACHE_DIR"] = cache_dir
        from pcenv.solver.build import build_system, make_stepper

        s = load_scenario(scenario, list(overrides) + [f"solver.kind={solver}"])
        out = {"case": name, "solver": solver}
        t0 = time.perf_counter()
        system = build_system(s)
        st = make_stepper(system, s.solver)
        out["setup_s"] = time.perf_counter() - t0
        if solver == "modal":
            out["modes"] = st.model.n_modes
            out["modal_cache_hit"] = st.cache_hit
            if st.cache_hit:
                out["warm_start_s"] = out["setup_s"]
            st.run(20)  # warm-up
            n = int(round(s.duration_s / s.solver.dt_s))
            wall = _fastest(st.reset, lambda: st.run(n), MODAL_REPEATS)
            out["repeats"] = MODAL_REPEATS
            out["missed_slack"] = st.missed_slack
        else:
            for _ in range(20):
                st.step()
            n = int(round(min(s.duration_s, reference_sim_s) / s.solver.dt_s))

            def run_reference():
                for _ in range(n):
                    st.step()

            wall = _fastest(st.reset, run_reference, REFERENCE_REPEATS)
            out["repeats"] = REFERENCE_REPEATS
        sim = n * s.solver.dt_s
        out.update(sim_s=sim, wall_s=wall, rtf=sim / wall, n_dof=system.n_dof, peak_rss_mb=_peak_rss_mb(),
                   dt_s=s.solver.dt_s, element_length_m=s.catenary.mesh.element_length_m)
        queue.put(out)
    except BaseException as exc:  # reported by the parent
        queue.put(f"{type(exc).__name__}: {exc}")


def run_case(name: str, scenario: str, overrides: list[str], solver: str, reference_sim_s: float = 1.0,
             cache_dir: str | None = None, timeout_s: float = 3600.0) -> dict:
    """One (case, solver) in a fresh process."""
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_run_one, args=(name, scenario, overrides, solver, reference_sim_s, cache_dir, q))
    p.start()
    try:
        res = q.get(timeout=timeout_s)
    finally:
        p.join(timeout=10)
        if p.is_alive():
            p.terminate()
    if isinstance(res, str):
        raise RuntimeError(f"benchmark case {name} ({solver}) failed: {res}")
    return res


def cold_start(scenario: str, overrides: list[str]) -> float:
    """Seconds to set up the modal solver from an empty modal cache (compiled kernels on disk)."""
    with tempfile.TemporaryDirectory(prefix="pcenv-cold-") as tmp:
        return run_case("cold", scenario, overrides, "modal", cache_dir=tmp)["setup_s"]


def span_scaling(quick: bool = False, spans=SPANS, progress=None) -> list[dict]:
    """Modal solver on the seed line (hybrid pantograph, 350 km/h) with more or fewer spans."""
    rows = []
    for n in spans:
        length = 50.0 * n
        ov = [f"catenary.n_spans={n}", "start_m=25", f"end_m={min(length - 25, 25 + 2.0 * 97.2)}",
              f"section_m=[25, {min(length - 25, 25 + 2.0 * 97.2)}]"]
        if quick:
            ov += ["catenary.mesh.element_length_m=0.5"]
        try:
            r = run_case(f"seed-{n}-spans", "seed-350-hybrid", ov, "modal")
            r["spans"] = n
        except RuntimeError as exc:
            r = {"case": f"seed-{n}-spans", "spans": n, "error": str(exc).split(": ", 2)[-1][:200]}
        rows.append(r)
        if progress:
            progress(r)
    return rows


def benchmark(quick: bool = False, with_envs: bool = True, with_spans: bool = False, reference_sim_s: float = 1.0,
              progress=None) -> dict:
    cases = []
    for name, scenario, ov, solvers in CASES:
        if quick and name.endswith("-0.5ms"):
            continue
        ov = list(ov) + (QUICK if quick else [])
        for solver in solvers:
            c = run_case(name, scenario, ov, solver, reference_sim_s=reference_sim_s)
            if solver == "modal" and not c["modal_cache_hit"]:  # that run filled the cache: time a warm one
                c = run_case(name, scenario, ov, solver, reference_sim_s=reference_sim_s)
            if solver == "modal":
                c["cold_start_s"] = cold_start(scenario, ov)
            cases.append(c)
            if progress:
                progress(c)
    for m in cases:
        base = m["case"].removesuffix("-0.5ms")
        r = next((c for c in cases if c["case"] == base and c["solver"] == "reference"), None)
        if m["solver"] == "modal" and r is not None:
            m["speedup_vs_reference"] = m["rtf"] / r["rtf"]
    report = {"cases": cases, "env": env_rates(quick) if with_envs else []}
    if with_spans:
        report["spans"] = span_scaling(quick, progress=progress)
    return report


def env_rates(quick: bool, n_steps: int = 1000) -> list[dict]:
    """Steps per second of each registered environment (empty when none are registered)."""
    try:
        import gymnasium as gym

        import pcenv.envs  # noqa: F401  (registers the ids)
    except ImportError:
        return []
    out = []
    for env_id in [k for k in gym.registry if k.startswith("pcenv/")]:
        env = gym.make(env_id)
        env.reset(seed=0)
        for _ in range(10):  # warm-up
            env.step(env.action_space.sample() * 0)
        env.reset(seed=0)
        t0 = time.perf_counter()
        done = 0
        for _ in range(n_steps if not quick else 50):
            _, _, term, trunc, _ = env.step(env.action_space.sample() * 0)
            done += 1
            if term or trunc:
                env.reset()
        out.append({"id": env_id, "steps_per_s": done / (time.perf_counter() - t0)})
        env.close()
    return out


def format_table(report: dict) -> str:
    lines = [f"{'case':<22}{'solver':<11}{'dt ms':>6}{'DOF':>7}{'modes':>7}{'sim s':>8}{'wall s':>9}"
             f"{'x real time':>13}{'setup s':>9}{'peak MB':>9}"]
    for c in report["cases"]:
        dt_ms = 1e3 * c.get("dt_s", float("nan"))
        lines.append(f"{c['case']:<22}{c['solver']:<11}{dt_ms:>6.2g}{c['n_dof']:>7}{c.get('modes', ''):>7}"
                     f"{c['sim_s']:>8.2f}{c['wall_s']:>9.2f}{c['rtf']:>13.3f}{c['setup_s']:>9.2f}"
                     f"{c['peak_rss_mb']:>9.0f}")
    for c in report["cases"]:
        if c["solver"] == "modal":
            lines.append(f"{c['case']}: modal {c.get('speedup_vs_reference', float('nan')):.0f}x faster than "
                         f"the reference; cold start {c['cold_start_s']:.1f} s, warm start {c['warm_start_s']:.2f} s")
    for e in report["env"]:
        lines.append(f"env {e['id']:<32}{e['steps_per_s']:>10.0f} steps/s")
    for r in report.get("spans", []):
        if "error" in r:
            lines.append(f"spans {r['spans']:>3}: failed ({r['error']})")
        else:
            lines.append(f"spans {r['spans']:>3}: {r['modes']:>6} modes, set-up {r['setup_s']:6.1f} s, "
                         f"{r['rtf']:7.1f}x real time, {r['peak_rss_mb']:6.0f} MB")
    return "\n".join(lines)
