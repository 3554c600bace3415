"""`pcenv benchmark`'s machinery on a tiny case (no timings are asserted)."""

from __future__ import annotations

import json

import pytest

from pcenv.benchmark import format_table, run_case
from tests.conftest import QUICK

TINY = QUICK + ["catenary.n_spans=3", "start_m=20", "end_m=90", "section_m=[30, 80]", "speed_kmh=250"]


@pytest.mark.parametrize("solver", ["modal", "reference"])
def test_run_case_reports_the_issue_schema(solver, tmp_path):
    r = run_case("tiny", "en50318", TINY, solver, reference_sim_s=0.2, cache_dir=str(tmp_path))
    for key in ("case", "solver", "sim_s", "wall_s", "rtf", "peak_rss_mb", "setup_s", "n_dof"):
        assert key in r
    assert r["solver"] == solver
    assert r["rtf"] == pytest.approx(r["sim_s"] / r["wall_s"])
    assert r["repeats"] >= 2  # the fastest of the repeated timed runs
    steps = r["sim_s"] / r["dt_s"]
    assert steps == pytest.approx(round(steps))
    if solver == "modal":
        assert r["sim_s"] == pytest.approx(70 / (250 / 3.6), abs=r["dt_s"])  # the whole run
        assert r["modes"] > 100 and r["modal_cache_hit"] is False  # a fresh cache folder
    else:
        assert r["sim_s"] == pytest.approx(0.2, abs=r["dt_s"])  # only the first 0.2 s
    json.dumps(r)  # plain JSON types


def test_format_table_lists_cases_speedups_and_envs():
    rep = {"cases": [
        {"case": "c", "solver": "modal", "n_dof": 10, "modes": 5, "sim_s": 1.0, "wall_s": 0.1, "rtf": 10.0,
         "setup_s": 0.5, "peak_rss_mb": 100.0, "speedup_vs_reference": 20.0, "cold_start_s": 3.0,
         "warm_start_s": 0.4},
        {"case": "c", "solver": "reference", "n_dof": 10, "sim_s": 1.0, "wall_s": 2.0, "rtf": 0.5,
         "setup_s": 0.1, "peak_rss_mb": 90.0}],
        "env": [{"id": "pcenv/X-v0", "steps_per_s": 123.0}],
        "spans": [{"spans": 5, "modes": 7, "setup_s": 1.0, "rtf": 3.0, "peak_rss_mb": 50.0},
                  {"spans": 40, "error": "out of memory"}]}
    text = format_table(rep)
    assert "20x faster" in text and "cold start 3.0 s" in text and "warm start 0.40 s" in text
    assert "pcenv/X-v0" in text and "123" in text
    assert "spans  40: failed (out of memory)" in text


def test_batched_benchmark_rows_and_table(tmp_path, capsys):
    """`pcenv benchmark --batched`'s rows: one per (copies, threads), threads above the copies
    skipped, the env rate is copy-steps (N times the vector steps) and below the kernel's alone
    plus noise, memory per copy as the environment reports it."""
    from pcenv.cli import main
    from pcenv.envs.vector_benchmark import format_batched

    out = tmp_path / "b.json"
    assert main(["benchmark", "--batched", "--quick", "--quiet", "--env", "pcenv/PantographLite-v0",
                 "--sizes", "1,3", "--threads", "1,2", "--json", str(out)]) == 0
    rep = json.loads(out.read_text())
    rows = rep["batched"]
    assert [(r["n_envs"], r["threads"]) for r in rows] == [(1, 1), (3, 1), (3, 2)]
    for r in rows:
        assert r["id"] == "pcenv/PantographLite-v0" and r["calls"] == 20
        assert 0.05 < r["env_over_kernel"] < 1.5
        assert r["env_over_kernel"] == pytest.approx(r["env_steps_per_s"] / r["kernel_steps_per_s"])
        assert 0.0 < r["kernel_share"] < 1.0  # the kernel's part of the env steps' own time
        assert 1e5 < r["bytes_per_copy"] < 16e6
    assert set(rep["single_steps_per_s"]) == {"pcenv/PantographLite-v0"}
    table = format_batched(rows, rep["single_steps_per_s"])
    assert table.count("\n") == len(rows) + 1 and "x |" in table
    capsys.readouterr()
    assert main(["benchmark", "--batched", "--sizes", "0,a"]) == 2
    assert "--sizes = '0,a': must be a comma-separated list of integers >= 1" in capsys.readouterr().err
    assert main(["benchmark", "--batched", "--env", "pcenv/Nope-v0"]) == 2
    assert "--env = 'pcenv/Nope-v0': must be one of" in capsys.readouterr().err


def test_batched_targets_interleave_and_judge(tmp_path, capsys, monkeypatch):
    """`pcenv benchmark --batched --targets`: per id the two ratios as medians over the rounds, each
    round's ratios from the four configurations' own summed step times (so a ratio is that quotient
    exactly), the verdicts against 0.9 and 1.7; --rounds only with --targets."""
    from pcenv.cli import main
    from pcenv.envs import vector_benchmark as vb

    row = vb.target_ratios("pcenv/PantographLite-v0", n_copies=3, rounds=3)
    assert row["rounds"] == 3 and row["calls"] == vb.TIMED_STEPS and len(row["per_round"]) == 3
    for key in ("env_over_kernel_1t", "two_over_one", "kernel_two_over_one"):
        vals = sorted(p[key] for p in row["per_round"])
        assert row[key] == vals[1] and row[key + "_range"] == [vals[0], vals[2]]
    for p in row["per_round"]:
        assert p["two_over_one"] == pytest.approx(p["env_steps_per_s_2t"] / p["env_steps_per_s_1t"])
        assert 0.05 < p["env_over_kernel_1t"] < 1.5
    assert row["env_over_kernel_met"] == (row["env_over_kernel_1t"] >= 0.9)
    assert row["two_over_one_met"] == (row["two_over_one"] >= 1.7)
    table = vb.format_targets([row])
    assert table.count("\n") == 2 and (" met" in table or "**missed**" in table)

    out = tmp_path / "t.json"
    assert main(["benchmark", "--batched", "--targets", "--quick", "--quiet", "--env", "pcenv/PantographLite-v0",
                 "--json", str(out)]) == 0
    rep = json.loads(out.read_text())["targets"]
    assert [r["id"] for r in rep] == ["pcenv/PantographLite-v0"] and rep[0]["n_envs"] == 64
    capsys.readouterr()
    assert main(["benchmark", "--batched", "--rounds", "3"]) == 2
    assert "--rounds = 3: is used by --targets only" in capsys.readouterr().err
    assert main(["benchmark", "--batched", "--targets", "--rounds", "0"]) == 2
    assert "--rounds = 0: must be an integer >= 1" in capsys.readouterr().err
