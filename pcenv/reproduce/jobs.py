"""Case files: a config hash, atomic writing, the resume check, loading back, the worker.

Each finished case is two files in ``OUT/cases/``: ``<case>.npz`` (or ``.csv``), the time series
with the columns of ``timeseries.csv`` (docs/cli.md), then ``<case>.json``, the record: the case,
its config hash, the resolved scenario and the summary. Both are written atomically (temporary
file, then rename) and the record comes last, so a record whose hash matches and whose series file
exists means a complete case. A re-run skips those, reruns cases whose config changed (another
hash) and never reads the temporary files an interrupted run may leave (``.<name>.*.tmp``).
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pcenv.config.loader import to_dict
from pcenv.config.schema import ScenarioParams
from pcenv.io import atomic_write_bytes, atomic_write_text

CASE_FORMAT = 1  # bump when the stored content changes: every case then reruns
SERIES_FORMATS = ("npz", "csv")


def config_hash(scenario: ScenarioParams | dict) -> str:
    """sha256 of the resolved scenario (its name left out) and the case format."""
    data = to_dict(scenario) if not isinstance(scenario, dict) else dict(scenario)
    data.pop("name", None)
    text = json.dumps({"format": CASE_FORMAT, "scenario": data}, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def record_path(out: Path, case_id: str) -> Path:
    return Path(out) / "cases" / f"{case_id}.json"


def series_path(out: Path, case_id: str, fmt: str) -> Path:
    return Path(out) / "cases" / f"{case_id}.{fmt}"


def read_record(out: Path, case_id: str) -> dict | None:
    """The stored record of a case, or None when there is none or it cannot be read."""
    try:
        rec = json.loads(record_path(out, case_id).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) else None


def is_done(out: Path, case_id: str, hash_: str) -> bool:
    """A complete case with this config hash is stored (record and its series file)."""
    rec = read_record(out, case_id)
    if rec is None or rec.get("format") != CASE_FORMAT or rec.get("hash") != hash_:
        return False
    fmt = rec.get("series_format")
    return fmt in SERIES_FORMATS and series_path(out, case_id, fmt).is_file()


# --------------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------------


def _series_bytes(columns: dict[str, np.ndarray], fmt: str) -> bytes:
    if fmt == "npz":
        buf = io.BytesIO()
        np.savez_compressed(buf, **{k: np.asarray(v) for k, v in columns.items()})
        return buf.getvalue()
    if fmt == "csv":
        import pandas as pd

        return pd.DataFrame(columns).to_csv(index=False, float_format="%.9g").encode("utf-8")
    raise ValueError(f"format={fmt!r}: allowed are {list(SERIES_FORMATS)}")


def write_case(out: Path, meta: dict, columns: dict[str, np.ndarray], fmt: str = "npz") -> Path:
    """Write the series, then the record (both atomically); returns the record path."""
    cases = Path(out) / "cases"
    cases.mkdir(parents=True, exist_ok=True)
    cid = meta["case"]
    atomic_write_bytes(series_path(out, cid, fmt), _series_bytes(columns, fmt))
    rec = dict(meta, format=CASE_FORMAT, series_format=fmt, series=f"{cid}.{fmt}")
    return atomic_write_text(record_path(out, cid), json.dumps(rec, indent=1, allow_nan=False))


def copy_case(out: Path, src_id: str, meta: dict) -> Path:
    """Store an already computed case (same config hash) under another case id."""
    src = read_record(out, src_id)
    fmt = src["series_format"]
    cid = meta["case"]
    atomic_write_bytes(series_path(out, cid, fmt), series_path(out, src_id, fmt).read_bytes())
    rec = dict(src, **meta, format=CASE_FORMAT, series_format=fmt, series=f"{cid}.{fmt}", copied_from=src_id)
    return atomic_write_text(record_path(out, cid), json.dumps(rec, indent=1, allow_nan=False))


def case_meta(case, hash_: str) -> dict:
    return {"case": case.id, "study": case.study, "study_kind": case.kind, "base": case.base,
            "model": case.model, "speed_kmh": case.speed_kmh, "variant": case.variant,
            "overrides": list(case.overrides), "scale": [list(kv) for kv in case.scale], "hash": hash_,
            "scenario": to_dict(case.scenario)}


# --------------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------------


@dataclass
class CaseData:
    """A stored case: its record and its time series (the timeseries.csv columns)."""

    record: dict
    columns: dict[str, np.ndarray]

    @property
    def id(self) -> str:
        return self.record["case"]

    @property
    def model(self) -> str:
        return self.record["model"]

    @property
    def scenario(self) -> dict:
        return self.record["scenario"]

    @property
    def summary(self) -> dict:
        return self.record["summary"]

    @property
    def speed_kmh(self) -> float:
        return float(self.scenario["speed_kmh"])

    @property
    def section_m(self) -> tuple[float, float]:
        a, b = self.scenario["section_m"]
        return float(a), float(b)

    @property
    def n_pantographs(self) -> int:
        return len(self.scenario["pantograph_offsets_m"])

    def n_collectors(self, i: int = 0) -> int:
        n = 0
        while f"p{i}_c{n}_fy_N" in self.columns:
            n += 1
        return n

    def col(self, name: str) -> np.ndarray:
        return self.columns[name]

    @property
    def t_s(self) -> np.ndarray:
        return self.columns["t_s"]

    def x(self, i: int = 0) -> np.ndarray:
        return self.columns[f"p{i}_x_m"]

    def in_section(self, i: int = 0) -> np.ndarray:
        x0, x1 = self.section_m
        x = self.x(i)
        return (x >= x0) & (x <= x1)

    def accel(self, i: int, strip: int, axis: str = "y") -> np.ndarray:
        return self.columns[f"p{i}_c{strip}_a{axis}_ms2"]

    @property
    def fs_hz(self) -> float:
        t = self.t_s
        return (len(t) - 1) / (t[-1] - t[0])


def load_case(out: Path, case_id: str) -> CaseData:
    rec = read_record(out, case_id)
    if rec is None:
        raise FileNotFoundError(record_path(out, case_id))
    path = series_path(out, case_id, rec["series_format"])
    if rec["series_format"] == "npz":
        with np.load(path) as z:
            cols = {k: z[k] for k in z.files}
    else:
        import pandas as pd

        df = pd.read_csv(path)
        cols = {k: df[k].to_numpy() for k in df.columns}
    return CaseData(rec, cols)


# --------------------------------------------------------------------------------------------
# the worker
# --------------------------------------------------------------------------------------------


def simulate_case(case, hash_: str) -> tuple[dict, dict[str, np.ndarray]]:
    """Simulate one case with its scenario's solver: its record (without the storage fields) and
    its time series; writes nothing (a worker on another machine returns these to the driver)."""
    from pcenv.simulation import simulate

    t0 = time.perf_counter()
    result = simulate(case.scenario, progress=False)
    meta = case_meta(case, hash_)
    meta["summary"] = result.summary()
    meta["wall_s"] = time.perf_counter() - t0
    meta["solver"] = result.solver
    meta["written"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    return meta, result.columns()


def store_case(out: str | Path, case, hash_: str, meta: dict, columns: dict, fmt: str = "npz",
               aliases: tuple = ()) -> dict[str, Any]:
    """Write a simulated case (and its aliases: same config, other ids) into ``out``."""
    write_case(Path(out), meta, columns, fmt)
    for alias in aliases:
        copy_case(Path(out), case.id, case_meta(alias, hash_))
    return {"case": case.id, "wall_s": meta["wall_s"], "aliases": [a.id for a in aliases]}


def run_case(out: str, case, hash_: str, fmt: str = "npz", aliases: tuple = ()) -> dict[str, Any]:
    """Simulate one case with its scenario's solver, store it (and its aliases); runs in a worker."""
    meta, columns = simulate_case(case, hash_)
    return store_case(out, case, hash_, meta, columns, fmt, aliases)


def clean_stale_temp(out: Path, older_than_s: float = 3600.0) -> int:
    """Remove temporary files of interrupted runs older than ``older_than_s`` (never read anyway)."""
    n = 0
    folder = Path(out) / "cases"
    now = time.time()
    for p in folder.glob(".*.tmp"):
        try:
            if now - p.stat().st_mtime > older_than_s:
                p.unlink()
                n += 1
        except OSError:
            pass
    return n


__all__ = ["CASE_FORMAT", "CaseData", "config_hash", "is_done", "load_case", "read_record", "run_case",
           "simulate_case", "store_case",
           "write_case", "copy_case", "case_meta", "clean_stale_temp"]
