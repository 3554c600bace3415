"""The compiled kernel's disk cache follows edits to the files it compiles in
(pcenv/solver/jit_cache.py)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

from pcenv.solver.modal import kernel as modal_kernel


def _run(folder):
    env = {**os.environ, "PYTHONPATH": str(folder), "NUMBA_CACHE_DIR": str(folder / "cache")}
    out = subprocess.run([sys.executable, "-c", "import main; print(main.g())"], env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.strip()


def test_an_edit_to_a_compiled_in_function_is_not_served_from_a_stale_cache(tmp_path):
    (tmp_path / "dep.py").write_text(textwrap.dedent("""
        from numba import njit

        @njit(cache=True)
        def f():
            return 1
    """))
    (tmp_path / "main.py").write_text(textwrap.dedent("""
        from numba import njit
        import dep
        from pcenv.solver.jit_cache import flush_if_changed

        @njit(cache=True)
        def g():
            return dep.f() * 10

        flush_if_changed("main", [g], [__file__, dep.__file__])
    """))
    assert _run(tmp_path) == "10"
    assert _run(tmp_path) == "10"  # from the cache
    (tmp_path / "dep.py").write_text((tmp_path / "dep.py").read_text().replace("return 1", "return 2"))
    assert _run(tmp_path) == "20"  # numba alone would serve the cached g (main.py did not change)


def test_the_kernel_stamps_the_files_it_compiles_in():
    folder = modal_kernel.run_steps._cache._cache_path
    stamp = os.path.join(folder, "modal_kernel.parts.sha256")
    import hashlib
    from pcenv.solver.modal import contact as modal_contact, lanes as modal_lanes, ops as modal_ops
    from pcenv.solver.modal import structs as modal_structs
    files = [modal_kernel.__file__, modal_ops.__file__, modal_lanes.__file__, modal_contact.__file__,
             modal_structs.__file__]
    digest = hashlib.sha256(b"".join(open(f, "rb").read() for f in files)).hexdigest()
    assert open(stamp).read() == digest


def test_functions_without_a_disk_cache_are_left_alone(tmp_path):
    """Under NUMBA_DISABLE_JIT the kernel's functions are plain Python, and a function compiled
    without cache=True keeps nothing on disk: nothing to flush, no stamp, no error."""
    from pcenv.solver.jit_cache import flush_if_changed

    (tmp_path / "part.py").write_text("x = 1\n")

    from numba import njit

    def plain():
        return 1

    uncached = njit(plain)  # numba gives it a cache object that keeps nothing on disk
    assert flush_if_changed("plain", [plain, uncached], [tmp_path / "part.py"]) is False
    assert not list(tmp_path.glob("*.sha256"))
