"""One frame of inverse kinematics: the bounded Levenberg–Marquardt marker fit.

:class:`MarkerFit` is built once per (model, tracked markers, tasks) and solves frame
after frame; it owns preallocated buffers and calls the shim directly (one call per
residual evaluation, one per exact Jacobian: Simbody's station Jacobian of the markers,
``stsbio.kinematics.marker_jacobian``), so a frame costs a few Jacobians.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..io.errors import DataFileError, DataFileWarning
from ..model import Model
from .ik_tasks import IKTaskSet

__all__ = ["MarkerFit"]


class MarkerFit:
    def __init__(self, model: Model, marker_names, marker_weights, tasks: IKTaskSet | None,
                 *, accuracy: float = 1e-5, max_iterations: int = 100,
                 cost_tol: float | None = None, broyden: bool = False):
        self.model = model
        self._sys = model._sys
        index = {n: i for i, n in enumerate(model.marker_names)}
        self.rows = np.array([index[n] for n in marker_names], dtype=int)
        self.sqrt_w = np.sqrt(np.asarray(marker_weights, dtype=float))
        dependent = {c.dependent_coordinate for c in model.spec.constraints if c.enforced}
        self.has_couplers = bool(dependent)
        fixed = np.array([bool(model.locked[i] or model.prescribed[i]
                               or name in dependent)
                          for i, name in enumerate(model.coordinate_names)])
        self.free = np.flatnonzero(~fixed)
        clamped = np.array([c.clamped for c in model.spec.coordinates()], dtype=bool)
        rng = np.asarray(model.coordinate_ranges, dtype=float)
        self.lower = np.where(clamped, rng[:, 0], -np.inf)[self.free]
        self.upper = np.where(clamped, rng[:, 1], np.inf)[self.free]
        self.fixed_q = np.array(model.default_q, dtype=float)
        self.accuracy = float(accuracy)
        self.max_iterations = int(max_iterations)
        self.broyden = bool(broyden)
        # converged when a step lowers the cost by less than this fraction of it
        self.cost_tol = self.accuracy ** 2 if cost_tol is None else float(cost_tol)
        self._coord_tasks(tasks)
        self._tree_depths(model, marker_names)
        self._pos = np.empty((model.n_markers, 3))
        self._u = np.zeros(model.n_coordinates)
        self._jac = np.empty((3 * model.n_markers, model.n_coordinates))

    def _tree_depths(self, model: Model, marker_names) -> None:
        """Depth (joints from ground) of each free coordinate's child body and of each
        tracked marker's body, for the outward assembly of a first frame."""
        parent = {j.child_body: j.parent_body for j in model.spec.joints}
        depth: dict[str, int] = {}

        def body_depth(b: str) -> int:
            if b in ("ground", "/ground") or b not in parent:
                return 0
            if b not in depth:
                depth[b] = body_depth(parent[b]) + 1
            return depth[b]

        coord_body = {c.name: j.child_body for j in model.spec.joints for c in j.coordinates}
        self.coord_depth = np.array([body_depth(coord_body[model.coordinate_names[i]])
                                     for i in self.free], dtype=int)
        marker_body = {m.name: m.body for m in model.spec.markers}
        self.marker_depth = np.array([body_depth(marker_body[n]) for n in marker_names],
                                     dtype=int)

    # ----------------------------------------------------------- coordinate tasks
    def _coord_tasks(self, tasks: IKTaskSet | None) -> None:
        self.task_index = np.zeros(0, dtype=int)
        self.task_sqrt_w = np.zeros(0)
        self.task_ref = np.zeros(0)
        self._task_file = None
        if tasks is None or not tasks.coordinate_tasks:
            return
        free = set(self.free.tolist())
        idx, w, ref, from_file = [], [], [], []
        for task in tasks.coordinate_tasks:
            if task.name not in self.model.coordinate_index:
                raise DataFileError(f"IKCoordinateTask[@name='{task.name}']: the model "
                                    f"'{self.model.name}' has no such coordinate",
                                    tasks.source, task.line)
            j = self.model.coordinate_index[task.name]
            if j not in free:
                warnings.warn(f"{tasks.source}:{task.line}: IKCoordinateTask "
                              f"'{task.name}' is ignored: the coordinate is locked, "
                              f"prescribed or coupled", DataFileWarning, stacklevel=4)
                continue
            if task.weight <= 0:
                continue
            value = self.model.default_q[j]
            if task.value_type == "manual_value":
                value = task.value
                if self.model.motion_types[j] == "rotational":
                    value = np.deg2rad(value)
            idx.append(j)
            w.append(np.sqrt(task.weight))
            ref.append(value)
            from_file.append(task.value_type == "from_file")
        self.task_index = np.array(idx, dtype=int)
        self.task_sqrt_w = np.array(w)
        self.task_ref = np.array(ref)
        if any(from_file):
            self._load_task_file(tasks, np.array(from_file))

    def _load_task_file(self, tasks: IKTaskSet, from_file: np.ndarray) -> None:
        from ..io.storage import find_column, read_storage
        if not tasks.coordinate_file:
            raise DataFileError("IKCoordinateTask with value_type from_file, but the "
                                "setup names no coordinate_file", tasks.source)
        table = read_storage(tasks.coordinate_file)
        deg = bool(table.attrs.get("in_degrees", False))
        cols = []
        for k in np.flatnonzero(from_file):
            j = self.task_index[k]
            values = table[find_column(table, self.model.coordinate_names[j])].to_numpy()
            if deg and self.model.motion_types[j] == "rotational":
                values = np.deg2rad(values)
            cols.append((k, values))
        self._task_file = (table.index.to_numpy(dtype=float), cols)

    def _task_reference(self, time: float) -> np.ndarray:
        if self._task_file is None:
            return self.task_ref
        t, cols = self._task_file
        ref = self.task_ref.copy()
        for k, values in cols:
            ref[k] = np.interp(time, t, values)
        return ref

    # ------------------------------------------------------------------ residuals
    def _full_q(self, x: np.ndarray, base: np.ndarray) -> np.ndarray:
        q = base.copy()
        q[self.free] = x
        if self.has_couplers:
            self._sys.satisfy_couplers(q, self._u)
        return q

    def _residual(self, q: np.ndarray, target: np.ndarray, valid: np.ndarray,
                  ref: np.ndarray) -> np.ndarray:
        self._sys.marker_positions(q, self._pos)
        d = (self._pos[self.rows] - target)[valid] * self.sqrt_w[valid, None]
        if self.task_index.size:
            return np.concatenate([d.ravel(), self.task_sqrt_w * (q[self.task_index] - ref)])
        return d.ravel()

    def _jacobian(self, x, base, r, target, valid, ref) -> np.ndarray:
        """Exact Jacobian of the weighted residual: one shim call (Simbody's station
        Jacobian of every marker, along the couplers), weights applied once."""
        q0 = self._full_q(x, base)
        self._sys.marker_jacobian(q0, self._jac, self.has_couplers)
        nm, n = self.model.n_markers, self.model.n_coordinates
        d = self._jac.reshape(nm, 3, n)[self.rows][valid][:, :, self.free]
        J = (d * self.sqrt_w[valid, None, None]).reshape(-1, x.size)
        if self.task_index.size:
            Jt = np.zeros((self.task_index.size, x.size))
            pos_in_free = {j: k for k, j in enumerate(self.free)}
            for i, j in enumerate(self.task_index):
                Jt[i, pos_in_free[j]] = self.task_sqrt_w[i]
            J = np.vstack([J, Jt])
        return J

    # ---------------------------------------------------------------------- solve
    def solve(self, target: np.ndarray, q_guess: np.ndarray, time: float = 0.0,
              *, assemble: bool = False) -> tuple[np.ndarray, np.ndarray, int]:
        """Fit one frame.  ``target`` (n_tracked, 3) metres, NaN rows skipped.
        ``assemble=True`` (a first frame, far from the guess) assembles outward from
        ground: stage d moves the coordinates of joints at depth <= d with the markers
        on bodies at depth <= d, then everything together.  This keeps limbs out of
        the local minima that a far-away pelvis or a straight default elbow (at its
        bound) pull them into.
        Returns (q, marker distances with NaN for skipped markers, iterations)."""
        n_it = 0
        if assemble and self.free.size:
            for d in range(1, int(self.coord_depth.max())):
                only = self.coord_depth <= d
                markers = self.marker_depth <= d
                if only.any() and markers.any():
                    q_guess, _, k = self._solve(target, q_guess, time, only, markers)
                    n_it += k
        q, dist, it = self._solve(target, q_guess, time, None, None)
        return q, dist, it + n_it

    def _solve(self, target, q_guess, time, only, marker_mask):
        valid = np.isfinite(target).all(axis=1)
        if marker_mask is not None:
            valid &= marker_mask
        ref = self._task_reference(time)
        base = np.array(q_guess, dtype=float)
        base[~np.isin(np.arange(base.size), self.free)] = self.fixed_q[
            ~np.isin(np.arange(base.size), self.free)]
        x = np.clip(base[self.free], self.lower, self.upper)
        if not valid.any() and not self.task_index.size:
            q = self._full_q(x, base)
            return q, np.full(len(self.rows), np.nan), 0
        q = self._full_q(x, base)
        r = self._residual(q, target, valid, ref)
        cost = r @ r
        lam = 1e-6
        it = 0
        step_tol = self.accuracy * 1e-1
        J = None
        need_jac, exact = True, False
        for it in range(1, self.max_iterations + 1):
            if need_jac:
                J = self._jacobian(x, base, r, target, valid, ref)
                need_jac, exact = False, True
            g = J.T @ r
            A = J.T @ J
            # variables held at a bound by the gradient are fixed for this step
            at_lo = (x <= self.lower) & (g > 0)
            at_hi = (x >= self.upper) & (g < 0)
            act = ~(at_lo | at_hi)
            if only is not None:
                act &= only
            diag = np.maximum(np.diag(A), 1e-12)
            done = False
            while True:
                dx = np.zeros_like(x)
                Aa = A[np.ix_(act, act)] + lam * np.diag(diag[act])
                try:
                    dx[act] = -np.linalg.solve(Aa, g[act])
                except np.linalg.LinAlgError:
                    dx[act] = -np.linalg.lstsq(Aa, g[act], rcond=None)[0]
                x_new = np.clip(x + dx, self.lower, self.upper)
                q_new = self._full_q(x_new, base)
                r_new = self._residual(q_new, target, valid, ref)
                cost_new = r_new @ r_new
                moved = np.max(np.abs(x_new - x)) if x.size else 0.0
                if cost_new <= cost:
                    step = x_new - x
                    converged = moved < step_tol or cost - cost_new <= self.cost_tol * cost_new
                    if converged:
                        # stop only on a step taken with an exact Jacobian
                        done = exact
                        need_jac = not exact
                    elif self.broyden:
                        # rank-one (Broyden) update instead of a new exact J
                        J += np.outer(r_new - r - J @ step, step / max(step @ step, 1e-300))
                        exact = False
                    else:
                        need_jac = True
                    x, q, r = x_new, q_new, r_new
                    cost = cost_new
                    lam = max(lam * 0.2, 1e-12)
                    break
                if not exact:  # a failed step with an updated J: refresh J first
                    need_jac = True
                    break
                lam *= 10.0
                if lam > 1e10 or moved < 1e-14:
                    done = True
                    break
            if done:
                break
        self._sys.marker_positions(q, self._pos)
        dist = np.linalg.norm(self._pos[self.rows] - target, axis=1)
        dist[~np.isfinite(target).all(axis=1)] = np.nan
        return q, dist, it
