"""The modal cache: processes that miss the same entry at once build it once (the others wait
for the builder's lock and read its entry); an entry is read back as written."""

import multiprocessing as mp
import os
import time

import numpy as np


def _slow_build_in(args):
    folder, log = args
    os.environ["PCENV_CACHE_DIR"] = folder
    from pcenv.solver.cache import cached_arrays

    def build():
        with open(log, "a") as fh:
            fh.write("built\n")
        time.sleep(1.0)  # long enough for the others to miss the entry and wait
        return {"a": np.arange(5.0)}

    arrays, hit = cached_arrays("test", "k1", build)
    return float(arrays["a"].sum()), hit


def test_workers_missing_one_entry_at_once_build_it_once(tmp_path):
    log = tmp_path / "builds.txt"
    with mp.get_context("fork").Pool(3) as pool:
        got = pool.map(_slow_build_in, [(str(tmp_path / "cache"), str(log))] * 3)
    assert log.read_text().count("built") == 1
    assert [s for s, _ in got] == [10.0, 10.0, 10.0]
    assert sorted(hit for _, hit in got) == [False, True, True]  # one build, two reads of it
    # and the next process reads the entry without building
    assert _slow_build_in((str(tmp_path / "cache"), str(log))) == (10.0, True)
    assert log.read_text().count("built") == 1
