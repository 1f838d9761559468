"""Stick figures of a model in the sagittal plane (x forward, y up): segments between joint
centres, the feet to their toe contacts, the forearms to the hands, the trunk to the head,
plus the chair's boxes and the floor."""
from __future__ import annotations

import numpy as np

__all__ = ["Skeleton"]


class Skeleton:
    """Precomputed segment list of a model; :meth:`segments` gives ground points at q."""

    def __init__(self, model):
        from ..kinematics import body_transforms  # noqa: F401  (checked import)
        self.model = model
        spec = model.spec
        self.bodies = list(model.body_names)
        self._bi = {b: i for i, b in enumerate(self.bodies)}
        # each body's joint centre (origin of the joint's child frame), in the body
        self.joint = {}
        children = {b: [] for b in self.bodies}
        for j in spec.joints:
            if j.child_body in self._bi:
                self.joint[j.child_body] = np.asarray(j.child_offset.translation, float)
                if j.parent_body in children:
                    children[j.parent_body].append(j.child_body)
        self.pairs = []     # (body a, point in a, body b, point in b)
        for b in self.bodies:
            for c in children[b]:
                self.pairs.append((c, self.joint[c], b, None))  # parent point: child's joint
        # leaf ends: toes (the foot's farthest-forward sphere), hands, head
        spheres = {}
        for g in spec.contact_geometry:
            if type(g).__name__ == "ContactSphereSpec":
                spheres.setdefault(g.body, []).append(np.asarray(g.location, float))
        for b in self.bodies:
            if children[b]:
                continue
            if b in spheres and len(spheres[b]) > 1:
                tip = max(spheres[b], key=lambda p: p[0])
            elif b in spheres:
                tip = spheres[b][0]
            else:
                tip = 2.0 * np.asarray(spec.body(b).mass_center, float) - self.joint.get(
                    b, np.zeros(3))
            self.pairs.append((b, self.joint.get(b, np.zeros(3)), b, tip))
        self.spheres = [(b, p) for b, ps in spheres.items() for p in ps]
        self.boxes = [g for g in spec.contact_geometry if type(g).__name__ == "ContactBoxSpec"]

    def _transforms(self, q):
        from ..kinematics import body_transforms
        st = self.model.make_state()
        st.q = np.asarray(q, float)
        return body_transforms(self.model, st)

    def segments(self, q) -> list:
        """[(body, (2, 2) array of x-y points)] of the figure at coordinates ``q``."""
        T = self._transforms(q)

        def at(body, p):
            M = T[self._bi[body]]
            return M[:3, :3] @ p + M[:3, 3]
        out = []
        for a, pa, b, pb in self.pairs:
            # a segment of body b: from its own joint centre (or a point pb in it) to a
            p1 = at(b, pb if pb is not None else self.joint.get(b, np.zeros(3)))
            out.append((b, np.array([at(a, pa)[:2], p1[:2]])))
        return out

    def draw(self, ax, q, *, color="k", alpha=1.0, chair=True) -> None:
        for body, pts in self.segments(q):
            left = body.endswith("_l")
            ax.plot(pts[:, 0], pts[:, 1], color=color, alpha=alpha * (0.45 if left else 1.0),
                    linewidth=2.0 if not left else 1.5, solid_capstyle="round")
        if chair:
            from matplotlib.patches import Rectangle
            for g in self.boxes:
                (cx, cy, _), (hx, hy, _) = g.location, g.half_dimensions
                ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="0.8",
                                       zorder=0))
            ax.axhline(0.0, color="0.5", linewidth=1.0, zorder=0)
        ax.set_aspect("equal")
