"""Side view of the wires around each pantograph and the recent contact force (matplotlib, lazy).

The messenger wire is drawn where the stepper can read its displacements (the reference solver);
the modal solver keeps mode shapes for the contact wire only, so under it the view has two panels
(contact wire, contact force) rather than an empty messenger panel.
"""

from __future__ import annotations

import numpy as np

WINDOW_M = 30.0  # shown ahead of and behind each pantograph
_NON_INTERACTIVE = ("agg", "pdf", "ps", "svg", "pgf", "cairo", "template")


class WireView:
    """Draws frames of one environment; holds its own figure."""

    def __init__(self, system, mode: str):
        self.mode = mode
        cat = system.catenary
        self.x = cat.geo.x_m
        self.cw_h = np.asarray(cat.static.cw_height_m, dtype=float)
        self.cw_dof = cat.cw_vertical_dofs()
        self.mw_h = np.array([cat.static.upper_height_m[("mw", i)] for i in range(len(self.x))])
        self.mw_dof = np.array([cat.free_index(("mw", i), "v") for i in range(len(self.x))])
        self.n_p = len(system.pantographs)
        self.messenger_shown = None  # known after the first frame
        self.fig = None

    def _heights(self, u: np.ndarray, h: np.ndarray, dofs: np.ndarray) -> np.ndarray:
        out = h.copy()
        ok = dofs >= 0
        out[ok] += u[dofs[ok]]
        return out

    def _figure(self):
        if self.fig is None:
            if self.mode == "human":
                import matplotlib.pyplot as plt

                plt.ion()
                self.fig = plt.figure(figsize=(4.8 * self.n_p, 4.8), dpi=80)
            else:
                from matplotlib.backends.backend_agg import FigureCanvasAgg
                from matplotlib.figure import Figure

                self.fig = Figure(figsize=(4.8 * self.n_p, 4.8), dpi=80)
                FigureCanvasAgg(self.fig)
        return self.fig

    def draw(self, u, positions_m, t_s, force_x_m, force_N, target_N, title: str):
        """One frame; ``force_x_m``/``force_N`` per pantograph (recent samples)."""
        fig = self._figure()
        fig.clf()
        cw = self._heights(u, self.cw_h, self.cw_dof)
        mw = self._heights(u, self.mw_h, self.mw_dof)
        self.messenger_shown = bool(np.isfinite(mw).all())
        rows = 3 if self.messenger_shown else 2
        axes = fig.subplots(rows, self.n_p, squeeze=False, sharex="col")
        for p in range(self.n_p):
            xp = float(positions_m[p])
            sel = (self.x >= xp - WINDOW_M) & (self.x <= xp + WINDOW_M)
            a_c, a_f = axes[rows - 2, p], axes[rows - 1, p]
            if self.messenger_shown:
                a_m = axes[0, p]
                a_m.plot(self.x[sel], mw[sel], color="tab:gray", lw=1.2)
                a_m.set_ylabel("messenger (m)")
            axes[0, p].set_title(f"pantograph {p}: x = {xp:.1f} m, t = {t_s:.3f} s", fontsize=9)
            a_c.plot(self.x[sel], cw[sel], color="tab:brown", lw=1.5)
            y_here = float(np.interp(xp, self.x, cw))
            a_c.plot([xp, xp], [y_here - 0.05, y_here], color="tab:blue", lw=3)
            a_c.plot([xp - 0.4, xp + 0.4], [y_here, y_here], color="tab:blue", lw=3)
            a_c.set_ylabel("contact wire (m)")
            fx, ff = force_x_m[p], force_N[p]
            keep = fx >= xp - WINDOW_M
            a_f.plot(fx[keep], ff[keep], color="tab:red", lw=1.0)
            a_f.axhline(target_N, color="k", lw=0.8, ls="--")
            a_f.set_ylabel("contact force (N)")
            a_f.set_xlabel("position (m)")
            a_f.set_xlim(xp - WINDOW_M, xp + WINDOW_M)
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        if self.mode == "human":
            import matplotlib
            import matplotlib.pyplot as plt

            if matplotlib.get_backend().lower() not in _NON_INTERACTIVE:
                fig.canvas.draw_idle()
                plt.pause(0.001)
            return None
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self):
        if self.fig is not None and self.mode == "human":
            import matplotlib.pyplot as plt

            plt.close(self.fig)
        self.fig = None
