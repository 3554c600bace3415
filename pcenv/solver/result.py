"""The result of a simulation: time series, the parameters they came from, statistics."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pcenv.config.loader import to_dict
from pcenv.config.schema import ScenarioParams
from pcenv.metrics import ForceStats, force_statistics, welch_spectrum

G_MS2 = 9.81


@dataclass
class RawHistory:
    """Arrays recorded by a run, one row per output step."""

    t_s: np.ndarray
    collector_x_m: np.ndarray  # (n_out, n_collectors)
    contact_force_N: np.ndarray  # (n_out, n_collectors)
    collector_disp_m: np.ndarray
    collector_accel_ms2: np.ndarray
    support_uplift_m: np.ndarray  # (n_out, n_interior_supports)
    contact_force_xyz_N: np.ndarray  # (n_out, n_collectors, 3): normal force plus friction, on the wire
    collector_accel_xyz_ms2: np.ndarray  # (n_out, n_collectors, 3): at each collector's accelerometer
    slack_droppers: np.ndarray  # (n_out,)
    active_set_iterations: np.ndarray


def merge_contacts(raw: RawHistory, groups: list[list[int]]) -> RawHistory:
    """The history per strip from one with several contacts per strip (``groups``: each strip's
    collectors, in order): forces summed, the position the contacts' mean, the accelerometer's
    motion (the strip's centre, the same for each of its contacts) taken from the first."""
    first = [g[0] for g in groups]

    def add(a):
        return np.stack([a[:, g].sum(axis=1) for g in groups], axis=1)

    return RawHistory(
        t_s=raw.t_s, collector_x_m=np.stack([raw.collector_x_m[:, g].mean(axis=1) for g in groups], axis=1),
        contact_force_N=add(raw.contact_force_N), collector_disp_m=raw.collector_disp_m[:, first],
        collector_accel_ms2=raw.collector_accel_ms2[:, first], support_uplift_m=raw.support_uplift_m,
        contact_force_xyz_N=add(raw.contact_force_xyz_N), collector_accel_xyz_ms2=raw.collector_accel_xyz_ms2[:, first],
        slack_droppers=raw.slack_droppers, active_set_iterations=raw.active_set_iterations)


@dataclass
class SimulationResult:
    """Time series of one run. Pantograph 0 leads; collector 0 is a pantograph's front strip."""

    scenario: ScenarioParams
    raw: RawHistory
    collector_of: list[tuple[int, int]]  # global collector -> (pantograph, strip)
    support_x_m: np.ndarray  # positions of the interior supports (uplift columns)
    wall_s: float = 0.0
    solver: str = "reference"

    # ----------------------------------------------------------------- access
    @property
    def t_s(self) -> np.ndarray:
        return self.raw.t_s

    @property
    def n_pantographs(self) -> int:
        return len(self.scenario.pantograph_offsets_m)

    def _cols(self, i: int) -> list[int]:
        return [g for g, (p, _) in enumerate(self.collector_of) if p == i]

    def position_m(self, i: int) -> np.ndarray:
        """Reference position of pantograph i along the line."""
        return self.scenario.start_m - self.scenario.pantograph_offsets_m[i] + self.scenario.speed_m_s * self.t_s

    def contact_force_N(self, i: int, strip: int | None = None) -> np.ndarray:
        cols = self._cols(i)
        if strip is not None:
            return self.raw.contact_force_N[:, cols[strip]]
        return self.raw.contact_force_N[:, cols].sum(axis=1)

    def strip_accel_ms2(self, i: int, strip: int, axis: int = 1) -> np.ndarray:
        """Acceleration of a strip's contact point along X (0), Y (1) or Z (2)."""
        return self.raw.collector_accel_xyz_ms2[:, self._cols(i)[strip], axis]

    def force_component_N(self, i: int, axis: int) -> np.ndarray:
        """Total contact force of pantograph i along X (0), Y (1) or Z (2), as it acts on the wire."""
        return self.raw.contact_force_xyz_N[:, self._cols(i), axis].sum(axis=1)

    def has_component(self, i: int, axis: int) -> bool:
        return bool(np.any(self.raw.contact_force_xyz_N[:, self._cols(i), axis] != 0.0))

    # ----------------------------------------------------------------- statistics
    def force_stats(self, i: int = 0, strip: int | None = None) -> ForceStats:
        s = self.scenario
        return force_statistics(self.t_s, self.contact_force_N(i, strip), self.position_m(i), s.section_m, s.band_hz)

    def _in_section(self, i: int) -> np.ndarray:
        x = self.position_m(i)
        x0, x1 = self.scenario.section_m
        return (x >= x0) & (x <= x1)

    def uplift_max_mm(self) -> float:
        x0, x1 = self.scenario.section_m
        sel = (self.support_x_m >= x0 - 1e-9) & (self.support_x_m <= x1 + 1e-9)
        if not sel.any():
            sel = np.ones_like(self.support_x_m, dtype=bool)
        return float(1e3 * self.raw.support_uplift_m[:, sel].max())

    def summary(self) -> dict:
        """The ``summary.json`` content (stable schema; see docs/cli.md)."""
        s = self.scenario
        pans = []
        for i in range(self.n_pantographs):
            cols = self._cols(i)
            inside = self._in_section(i)
            acc = self.raw.collector_accel_xyz_ms2[inside][:, cols, :]
            peak = {ax: float(np.abs(acc[:, :, k]).max()) / G_MS2 for k, ax in enumerate("xyz")}
            x = self.position_m(i)
            comp = {}
            for k, key in ((0, "force_x"), (2, "force_z")):
                comp[key] = force_statistics(self.t_s, self.force_component_N(i, k), x, s.section_m,
                                             s.band_hz).to_dict() if self.has_component(i, k) else None
            pans.append({
                "name": s.pantograph.name,
                "total": self.force_stats(i).to_dict(),
                "collectors": [self.force_stats(i, j).to_dict() for j in range(len(cols))] if len(cols) > 1 else [],
                "force_x": comp["force_x"],
                "force_z": comp["force_z"],
                "accel_peak_g": peak,
            })
        return {
            "scenario": s.name,
            "speed_kmh": s.speed_kmh,
            "band_hz": list(s.band_hz),
            "section_m": list(s.section_m),
            "uplift_max_mm": self.uplift_max_mm(),
            "pantographs": pans,
            "solver": self.solver,
            "wall_s": self.wall_s,
        }

    def spectrum(self, i: int = 0, quantity: str = "force", strip: int = 0, resolution_hz: float = 1.0):
        """Welch spectrum of the contact force or a strip's vertical acceleration in the section."""
        inside = self._in_section(i)
        sig = self.contact_force_N(i) if quantity == "force" else self.strip_accel_ms2(i, strip, 1)
        fs = 1.0 / (self.t_s[1] - self.t_s[0])
        return welch_spectrum(sig[inside], fs, resolution_hz)

    # ----------------------------------------------------------------- export
    def columns(self) -> dict[str, np.ndarray]:
        out = {"t_s": self.t_s}
        raw = self.raw
        for i in range(self.n_pantographs):
            out[f"p{i}_x_m"] = self.position_m(i)
            out[f"p{i}_fy_N"] = self.contact_force_N(i)
            out[f"p{i}_fx_N"] = self.force_component_N(i, 0)  # zero for vertical (lumped) models
            out[f"p{i}_fz_N"] = self.force_component_N(i, 2)
            for j, g in enumerate(self._cols(i)):
                out[f"p{i}_c{j}_fy_N"] = raw.contact_force_N[:, g]
                for k, ax in enumerate("xyz"):
                    out[f"p{i}_c{j}_a{ax}_ms2"] = raw.collector_accel_xyz_ms2[:, g, k]
        for k, x in enumerate(self.support_x_m):
            out[f"uplift_s{k}_m"] = self.raw.support_uplift_m[:, k]
        return out

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.columns())

    def params_dict(self) -> dict:
        return to_dict(self.scenario)

    def write(self, out_dir: str | Path, fmt: str = "csv") -> list[Path]:
        """Write timeseries.csv|parquet, scenario.json, then summary.json, each atomically.

        Each file is either its previous complete version or the new complete one, never a
        part; summary.json is written last, so a new summary.json means the whole set is new.
        """
        from pcenv.io import atomic_write_bytes, atomic_write_text

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        df = self.to_pandas()
        if fmt == "parquet":
            import io

            buf = io.BytesIO()
            df.to_parquet(buf, index=False)
            written.append(atomic_write_bytes(out / "timeseries.parquet", buf.getvalue()))
        elif fmt == "csv":
            written.append(atomic_write_text(out / "timeseries.csv", df.to_csv(index=False, float_format="%.9g")))
        else:
            raise ValueError(f"format={fmt!r}: allowed are 'csv' and 'parquet'")
        written.append(atomic_write_text(out / "scenario.json", json.dumps(self.params_dict(), indent=2)))
        written.append(atomic_write_text(out / "summary.json", json.dumps(self.summary(), indent=2)))
        return written

    def plot(self, path: str | Path | None = None, i: int = 0):
        from pcenv.plotting import plot_result

        return plot_result(self, path, i)
