"""The train as one coupled system of ``coupling.Coupler`` (docs/train.md, "Iterated coupling").

The structure is the train's ODE (every vehicle and coupling), the liquid side every exchanging
tank wagon's slosh model; the exchanged load is the stacked generalised force ramp of those
wagons (flat, wagon after wagon, ``TankWagon.ext``). With ``coupling.iterations = 1`` the step is
the explicit exchange (each wagon's load lagged one step, its instantaneous part in its mass
matrix); above 1 the whole train's step is repeated from a checkpoint, the loads relaxed with
Aitken over all wagons at once, until the largest change is below ``coupling.tolerance`` of
the lightest exchanging wagon's weight. A mixin of ``train_model.TrainModel``.
"""

from __future__ import annotations

import copy

import numpy as np

from .errors import NumericalError
from .wagon import layout as L

N = L.N_DOF


class TrainCoupling:
    """``coupling.Coupler``'s coupled-system protocol for ``TrainModel`` (module docstring)."""

    def tank_states(self):
        """The exchanging wagons' tank states at the step's start (as ``_tank_states`` gives them)."""
        return self._states

    @property
    def ext(self) -> np.ndarray:
        """The exchanging wagons' accepted loads at the end of the last step, flat."""
        return np.concatenate([w.ext for w in self._xw]) if self._xw else np.zeros(0)

    @property
    def ext_prev(self) -> np.ndarray:
        """The same at its start."""
        return np.concatenate([w.ext_prev for w in self._xw]) if self._xw else np.zeros(0)

    def save(self):
        """The train's integrator state and every exchanging wagon's (its liquid included)."""
        s = self.stepper
        return (s.t, s.y.copy(), s.h, copy.deepcopy(s.t_events), copy.deepcopy(s.y_events),
                [w.checkpoint() for w in self._xw])

    def load(self, saved) -> None:
        """Back to ``save``'s state, with a fresh solver."""
        t, y, h, te, ye, wagons = saved
        self.stepper.reset(t, y)
        self.stepper.h, self.stepper.t_events, self.stepper.y_events = h, copy.deepcopy(te), copy.deepcopy(ye)
        for w, c in zip(self._xw, wagons, strict=True):
            w.restore(c)
        for k in self._xk:
            self._restack(int(k))
        if self._batch is not None:
            self._batch.pull()

    def step(self, t0: float, dt: float, e0: np.ndarray, e1: np.ndarray, start) -> np.ndarray:
        """The train under the exchanged loads ramping from e0 to e1 (flat) to t0 + dt, then
        every exchanging wagon's liquid over its tank motion from ``start``; their new loads."""
        t1 = t0 + dt
        self._set_ramps(t0, t1, np.reshape(e0, (-1, N)), np.reshape(e1, (-1, N)))
        y = self.stepper.advance_to(t1)
        if not np.all(np.isfinite(y)):
            raise NumericalError("train state became NaN", t1, "lower run.exchange_step")
        ydot = self._f_at(t1, y)
        self._states = self._tank_states(t1, y, ydot=ydot)
        if self._batch is not None:
            self._exchange_batch(t0, dt, start, self._states, y, ydot)
            return self.ext
        sent = {i: self.wagons[i].submit(t0, dt, start[i], self._states[i]) for i in self._remote}  # all at once
        for i, (o, w) in enumerate(zip(self.off, self.wagons, strict=True)):  # then in wagon order
            if i in sent:
                w.finish(sent[i], t1, self._states[i], y[o:o + 2 * N], ydot[o + N:o + 2 * N])
            elif w is not None and w.exchanging:
                w.exchange(t0, dt, start[i], self._states[i], y[o:o + 2 * N], ydot[o + N:o + 2 * N])
        return self.ext

    def accept(self, ext_used: np.ndarray, ext: np.ndarray, fresh: bool) -> None:
        """The step's loads: ``ext_used`` at its start, ``ext`` at its end (flat)."""
        for j, w in enumerate(self._xw):
            w.ext_prev, w.ext = ext_used[j * N:(j + 1) * N].copy(), ext[j * N:(j + 1) * N].copy()
        if fresh:
            self.stepper.solver = None
