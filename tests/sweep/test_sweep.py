"""``pcenv sweep``: the grid's parsing and refusals, the table against a direct simulation, the
same table from one and two worker processes, resume, a failing case recorded, an interrupt."""

import numpy as np
import pandas as pd
import pytest

from pcenv.errors import ConfigError, SimulationError
from pcenv.sweep import build_cases, parse_axis, parse_grid, sweep
from pcenv.sweep.run import SweepInterrupted

SHORT = ["end_m=80", "section_m=[40, 80]", "catenary.mesh.element_length_m=0.5", "solver.dt_s=0.001",
         "solver.kind=modal"]
GRID = ["speed_kmh=250,300", "pantograph.contact_stiffness_N_m=50000:100000:50000"]


def test_axes_lists_and_ranges_with_the_stop_included():
    assert parse_axis("speed_kmh=250:350:50").values == ("250", "300", "350")
    assert parse_axis("x=0.1:0.3:0.1").values == ("0.1", "0.2", "0.3")  # not 0.30000000000000004, and 0.3 kept
    assert parse_axis("x=3:1:-1").values == ("3", "2", "1")
    assert parse_axis("x=1:2:0.4").values == ("1", "1.4", "1.8")  # the stop where no step lands on it: left out
    assert parse_axis("pantograph.kind= rigid, hybrid").values == ("rigid", "hybrid")


@pytest.mark.parametrize("spec, says", [("speed_kmh", "key=v1"), ("=1,2", "names no key"), ("x=", "gives no value"),
                                        ("x=300:250:50", "empty"), ("x=1:2:0", "must not be 0"),
                                        ("x=a:2:1", "not a number"), ("x=1,,2", "empty value"),
                                        ("x=1,1", "twice"), ("x=1:2", "key=v1")])
def test_bad_axes_are_refused_naming_what_is_wrong(spec, says):
    with pytest.raises(ConfigError, match=says):
        parse_axis(spec)


def test_bad_grids_are_refused_before_any_case_runs(tmp_path):
    with pytest.raises(ConfigError, match="given twice"):
        parse_grid(["x=1,2", "x=3"])
    with pytest.raises(ConfigError, match="at least one axis"):
        parse_grid([])
    with pytest.raises(ConfigError, match="pantograph.contact_stiffness = .1e5.: unknown key"):  # the key named
        build_cases("en50318", parse_grid(["pantograph.contact_stiffness=1e5"]), SHORT)
    with pytest.raises(ConfigError, match="speed_kmh"):  # a value of the wrong type, named with its key
        build_cases("en50318", parse_grid(["speed_kmh=fast"]), SHORT)
    with pytest.raises(ConfigError, match="random irregularity"):  # repeats of a deterministic case
        build_cases("en50318", parse_grid(["speed_kmh=250"]), SHORT, repeats=2)
    with pytest.raises(ConfigError, match="unknown key"):  # nothing ran: no folder was made
        sweep("en50318", ["nope=1,2"], tmp_path / "never", SHORT, progress=False)
    assert not (tmp_path / "never").exists()


def _numbers(table):
    return table.drop(columns=["wall_s"]).reset_index(drop=True)


def test_the_table_is_the_simulations_and_the_same_from_one_or_two_processes(tmp_path):
    from pcenv.config.bundled import load_scenario
    from pcenv.simulation import simulate

    two = sweep("en50318", GRID, tmp_path / "two", SHORT, jobs=2, progress=False)
    one = sweep("en50318", GRID, tmp_path / "one", SHORT, jobs=1, progress=False)
    t = two.table
    assert len(t) == 4 and (t["status"] == "ok").all()
    assert list(t["speed_kmh"]) == [250.0, 250.0, 300.0, 300.0]
    assert list(t["pantograph.contact_stiffness_N_m"]) == [50000.0, 100000.0, 50000.0, 100000.0]
    pd.testing.assert_frame_equal(_numbers(one.table), _numbers(t))
    direct = simulate(load_scenario("en50318", SHORT + ["speed_kmh=300", "pantograph.contact_stiffness_N_m=1e5"]),
                      progress=False).summary()["pantographs"][0]["total"]
    row = t.iloc[3]
    for stat in ("mean_N", "std_N", "stat_min_N", "max_N", "loss_pct"):
        assert row[f"p0_{stat}"] == direct[stat]
    assert row["p0_std_N"] < t.iloc[2]["p0_std_N"]  # (stiffer contact, less fluctuation here: the table ranks)
    back = pd.read_parquet(tmp_path / "two" / "results.parquet")
    pd.testing.assert_frame_equal(back, t)
    csv = pd.read_csv(tmp_path / "two" / "results.csv")
    assert np.allclose(csv["p0_std_N"], t["p0_std_N"], rtol=1e-8)
    assert sorted(p.name for p in two.plots) == ["loss_pct.png", "max_N.png", "mean_N.png", "stat_min_N.png",
                                                 "std_N.png"]


def test_resume_skips_finished_cases_and_a_failing_case_is_recorded(tmp_path, monkeypatch):
    from pcenv.reproduce import jobs as J

    real = J.run_case

    def flaky(out, case, hash_, fmt="npz", aliases=()):
        if "speed_kmh=300" in case.id and "=100000" in case.id:
            raise SimulationError("diverged (a deliberate failure)", step=3, time_s=0.003)
        return real(out, case, hash_, fmt, aliases)

    monkeypatch.setattr(J, "run_case", flaky)
    first = sweep("en50318", GRID, tmp_path, SHORT, jobs=1, progress=False, plots=False)
    assert first.n_run == 4 and len(first.failures) == 1
    t = first.table
    bad = t[t["status"] == "failed"]
    assert len(bad) == 1 and "deliberate failure" in bad.iloc[0]["error"] and np.isnan(bad.iloc[0]["p0_std_N"])
    assert (t[t["status"] == "ok"]["p0_std_N"] > 0).all()
    monkeypatch.setattr(J, "run_case", real)
    again = sweep("en50318", GRID, tmp_path, SHORT, jobs=1, progress=False, plots=False)
    assert again.n_skipped == 3 and again.n_run == 1 and not again.failures  # only the failed case reruns
    assert (again.table["status"] == "ok").all()
    pd.testing.assert_frame_equal(_numbers(again.table).iloc[:3], _numbers(t).iloc[:3])


def test_an_interrupt_leaves_the_table_of_the_finished_cases(tmp_path, monkeypatch):
    sweep("en50318", ["speed_kmh=250"], tmp_path, SHORT, jobs=1, progress=False, plots=False)
    from pcenv.sweep import run as R

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(R, "run_cases", interrupted)
    with pytest.raises(SweepInterrupted) as info:
        sweep("en50318", ["speed_kmh=250,300"], tmp_path, SHORT, jobs=1, progress=False)
    table = pd.read_csv(tmp_path / "results.csv")
    assert list(table["speed_kmh"]) == [250.0] and info.value.outcome.n_cases == 2


def test_the_ray_backend_gives_the_local_backends_table(tmp_path):
    """A local Ray of 2 CPUs: each case a task, stored by the driver; the same table (wall time aside)."""
    pytest.importorskip("ray")
    local = sweep("en50318", GRID, tmp_path / "local", SHORT, jobs=2, progress=False, plots=False)
    on_ray = sweep("en50318", GRID, tmp_path / "ray", SHORT, backend="ray", jobs=2, progress=False, plots=False)
    assert on_ray.n_run == 4 and not on_ray.failures
    pd.testing.assert_frame_equal(_numbers(on_ray.table), _numbers(local.table))
    again = sweep("en50318", GRID, tmp_path / "ray", SHORT, backend="ray", jobs=2, progress=False, plots=False)
    assert again.n_skipped == 4 and again.n_run == 0  # resumed without starting Ray


def test_without_ray_the_backend_says_how_to_install_it(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ray", None)  # (import ray then raises ImportError)
    with pytest.raises(ConfigError, match=r"pip install 'pcenv\[ray\]'"):
        sweep("en50318", GRID, tmp_path / "x", SHORT, backend="ray", progress=False)
    assert not (tmp_path / "x").exists()
    with pytest.raises(ConfigError, match="--address"):
        sweep("en50318", GRID, tmp_path / "x", SHORT, address="ray://head:10001", progress=False)


def test_repeats_vary_the_random_irregularitys_seed():
    rough = SHORT + ["irregularity={random_profile: {seed: 7, wavelength_m: [1.0, 10.0], rms_m: 0.001, length_m: 200.0}}"]
    cases = build_cases("en50318", parse_grid(["speed_kmh=250,300"]), rough, repeats=3)
    assert [(c.values["speed_kmh"], c.repeat) for c in cases] == [("250", 0), ("250", 1), ("250", 2), ("300", 0),
                                                                   ("300", 1), ("300", 2)]
    assert [c.case.scenario.irregularity.random_profile.seed for c in cases] == [7, 8, 9, 7, 8, 9]
    assert len({c.case.id for c in cases}) == 6 and cases[1].case.id.endswith("__rep1")
