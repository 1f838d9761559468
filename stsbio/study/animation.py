"""An animated GIF of a replayed solution (the stick figure of :mod:`.stick`), written with
Pillow (no ffmpeg needed) atomically."""
from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..atomic import atomic_write_bytes
from .stick import Skeleton

__all__ = ["write_gif"]


def write_gif(a, path, fps: float = 20.0, skeleton=None) -> int:
    """Write ``path`` (a GIF) of the whole simulation at ``fps``; returns the frame count."""
    from PIL import Image
    rec = a.replay.evaluation.record
    sk = skeleton or Skeleton(a.replay.model)
    times = np.arange(rec.t[0], rec.t[-1] + 1e-9, 1.0 / fps)
    frames = []
    fig = Figure(figsize=(3.6, 4.0), dpi=72)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    for t in times:
        ax.clear()
        q = np.array([np.interp(t, rec.t, rec.q[:, j]) for j in range(rec.q.shape[1])])
        sk.draw(ax, q, color="#1f3b73")
        ax.set_xlim(-0.6, 0.9)
        ax.set_ylim(-0.05, 1.9)
        ax.set_title(f"{a.key}  t = {t:.2f} s", fontsize=9)
        ax.tick_params(labelsize=6)
        canvas.draw()
        frames.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).convert(
            "P", palette=Image.ADAPTIVE, colors=64))
    buf = io.BytesIO()
    frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:],
                   duration=int(round(1000 / fps)), loop=0)
    atomic_write_bytes(path, buf.getvalue(), fsync=False)
    return len(frames)
