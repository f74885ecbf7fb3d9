"""The dynamics on the GPU: each frame the control points' displacements, the swaying
individuals' bends and the fish's places go up, and the shaders build the moving detail from
them (paper section 6; ours in the vertex stage instead of a geometry shader):

- a tip along a control chain (an anemone's tentacle) is bent along the chain: tips.glsl
  moves each of its vertices by a Catmull-Rom curve through the chain points'
  displacements, by the vertex's height along the tip;
- an individual with branch chains (a seaweed's blades, a sea fan) sways as a whole: its base
  mesh bends by bend * (h / reach)^2 at height h over its base (base.glsl, ``in_sway``) and
  its rigid tips move with it, by the same formula at their base, so they stay on it;
- fish move to their agents' places and headings, and swim (base.glsl's body wave).

    gpu = MotionGpu(renderer, layout)     # the tables that stay put (a MotionLayout)
    gpu.update(frame)                     # a MotionFrame: before the frame is drawn
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from reefcli.formats.motion import MotionFrame, MotionLayout
from reefcli.render.meshes import posed_variant_boxes

NO_SLOT = 0xFFFFFFFF
SWIM_AMPLITUDE = 0.06  # of the body's length, at the tail
SWIM_HZ = 2.5  # tail beats per second


class MotionGpu:
    def __init__(self, renderer, layout: MotionLayout):
        self.renderer, self.layout = renderer, layout
        ctx, reef = renderer.ctx, renderer.reef
        pop = reef.pop
        self.sway_slot = np.full(len(pop.x), -1, np.int64)
        self.sway_slot[layout.sway_individual] = np.arange(len(layout.sway_individual))
        base = np.column_stack([pop.x, pop.y, np.asarray(reef.z)])[layout.sway_individual]
        self._sway_base = np.column_stack([base, np.zeros(len(base))]).astype(np.float32)
        self.points = ctx.buffer(reserve=max(layout.n_points, 1) * 16, dynamic=True)
        self.sway = ctx.buffer(reserve=max(len(layout.sway_individual), 1) * 32, dynamic=True)
        self.tips = renderer.tips
        self.moving_tips = 0
        if self.tips is not None:
            slots, table = tip_tables(reef.instances["individual"], layout, self.sway_slot)
            self.moving_tips = len(table)
            self.slots = ctx.buffer(slots)
            self.table = ctx.buffer(table if len(table) else np.zeros((1, 4), np.int32))
        self._species_tables()
        self.reach = 0.0

    def _species_tables(self) -> None:
        """Per species drawn, the rows that sway and the rows that are fish."""
        lay = self.layout
        fish_slot = np.full(len(self.sway_slot), -1, np.int64)
        fish_slot[lay.fish_individual] = np.arange(len(lay.fish_individual))
        self.species = []
        for sp in self.renderer.base_pass.species:
            rest = sp.geom
            sway = self.sway_slot[rest.individual]
            fish = fish_slot[rest.individual]
            if (sway >= 0).any() or (fish >= 0).any():
                self.species.append((sp, rest, sway, fish,
                                     _swim(sp) if (fish >= 0).any() else None))

    def update(self, frame: MotionFrame) -> None:
        lay = self.layout
        if lay.n_points:
            d = np.zeros((lay.n_points, 4), np.float32)
            d[:, :3] = frame.displacement
            self.points.write(d.tobytes())
        bend = np.asarray(frame.bend, np.float32)
        if len(bend):
            table = np.empty((len(bend), 2, 4), np.float32)
            table[:, 0, :3], table[:, 0, 3] = bend, lay.sway_reach
            table[:, 1] = self._sway_base
            self.sway.write(table.tobytes())
        reach = [np.abs(frame.displacement).max(initial=0.0) * np.sqrt(3.0),
                 np.abs(bend).max(initial=0.0) * np.sqrt(3.0)]
        self.reach = float(sum(reach))
        for sp, rest, sway_slot, fish_slot, swim in self.species:
            geom, row_sway = rest, None
            if (fish_slot >= 0).any():
                rows = np.flatnonzero(fish_slot >= 0)
                inst = rest.instances.copy()
                k = fish_slot[rows]
                inst[rows, :3] = frame.fish_position[k]
                inst[rows, 4] = frame.fish_yaw[k]
                lo, hi = rest.row_lo.copy(), rest.row_hi.copy()
                lo[rows], hi[rows] = posed_variant_boxes(sp.reef_arrays,
                                                         rest.row_variant[rows], inst[rows])
                geom = replace(rest, instances=inst, row_lo=lo, row_hi=hi)
            if (sway_slot >= 0).any():
                rows = np.flatnonzero(sway_slot >= 0)
                row_sway = np.zeros((len(rest.instances), 4), np.float32)
                row_sway[rows, :3] = bend[sway_slot[rows]]
                row_sway[rows, 3] = lay.sway_reach[sway_slot[rows]]
            sp.geom = geom
            sp.buffers.set_motion(geom, row_sway)
            sp.swim = swim
        self._refit_batches()

    def _refit_batches(self) -> None:
        """The moving species' batch boxes (the renderer's frustum cull) hold their rows as
        they are now, grown by the reach of the sway and the chains."""
        r = self.renderer
        if not hasattr(self, "_rest_boxes"):
            self._rest_boxes = (r.bbox_min.copy(), r.bbox_max.copy())
        lo0, hi0 = self._rest_boxes
        for sp, _rest, _s, _f, _w in self.species:
            g = sp.geom
            for b, (first, count) in g.batch_rows.items():
                if count:
                    rows = slice(first, first + count)
                    r.bbox_min[b] = np.minimum(lo0[b], g.row_lo[rows].min(0)) - self.reach
                    r.bbox_max[b] = np.maximum(hi0[b], g.row_hi[rows].max(0)) + self.reach

    def bind(self) -> None:
        """The tip pass's storage buffers 7..10 (tips.glsl)."""
        self.slots.bind_to_storage_buffer(7)
        self.table.bind_to_storage_buffer(8)
        self.points.bind_to_storage_buffer(9)
        self.sway.bind_to_storage_buffer(10)

    def release(self) -> None:
        if hasattr(self, "_rest_boxes"):
            self.renderer.bbox_min[:], self.renderer.bbox_max[:] = self._rest_boxes
        for sp, rest, _s, _f, _w in self.species:
            sp.geom = rest
            sp.buffers.set_motion(rest, None)
            sp.swim = None
        for buf in (self.points, self.sway, *((self.slots, self.table) if self.tips else ())):
            buf.release()


def tip_tables(individual: np.ndarray, layout: MotionLayout, sway_slot: np.ndarray):
    """Per tip instance its slot in the moving tips' table (NO_SLOT: still), and the table:
    per slot (first control point, points, sway slot or -1, 0). An individual's instances
    are its variant's anchors in order (bake), so a tip chain's instance is the
    individual's first plus the chain's anchor."""
    individual = np.asarray(individual, np.int64)
    first = np.full(len(sway_slot), -1, np.int64)
    who, at = np.unique(individual, return_index=True)
    first[who] = at
    entries: dict[int, tuple[int, int, int]] = {}
    starts = layout.chain_start
    for c in np.flatnonzero(layout.chain_anchor >= 0).tolist():
        owner = int(layout.chain_owner[c])
        if first[owner] < 0:
            continue
        entries[int(first[owner] + layout.chain_anchor[c])] = (
            int(starts[c]), int(starts[c + 1] - starts[c]), int(sway_slot[owner]))
    for i in np.flatnonzero(np.isin(individual, layout.sway_individual)).tolist():
        entries.setdefault(i, (-1, 0, int(sway_slot[individual[i]])))
    slots = np.full(len(individual), NO_SLOT, np.uint32)
    order = sorted(entries)
    slots[order] = np.arange(len(order), dtype=np.uint32)
    table = np.array([(*entries[i], 0) for i in order], np.int32).reshape(-1, 4)
    return slots, table


def apply_motion(renderer, frame: MotionFrame | None) -> None:
    """Renderer.set_motion: the GPU tables made again when the layout changes, released
    (the reef at rest) for None."""
    gpu = renderer.motion
    if gpu is not None and (frame is None or frame.layout is not gpu.layout):
        gpu.release()
        renderer.motion = gpu = None
    if frame is not None:
        if gpu is None:
            renderer.motion = gpu = MotionGpu(renderer, frame.layout)
        gpu.update(frame)
    if renderer.tips is not None:
        renderer.tips.motion = gpu if gpu is not None and gpu.moving_tips else None


def _swim(sp) -> tuple[float, float, float, float] | None:
    """base.glsl's u_swim for a fish species: its variants' body length along +x."""
    arrays = sp.reef_arrays
    pts = np.asarray(arrays["points"], np.float64)
    if not len(pts):
        return None
    length = float(pts[:, 0].max() - pts[:, 0].min())
    return (SWIM_AMPLITUDE, length, SWIM_HZ, 1.0)
