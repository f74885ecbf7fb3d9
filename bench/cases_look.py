"""What the paper's four views show, measured from the ID pass (issue: the reef looks like a
reef): per view at 1280x720, the share of the seabed's pixels covered by sealife, the species
seen, the largest species' share of the covered pixels, how far the colour of one species'
individuals varies, how many pairs of individuals within 15 m of the camera share a mesh,
and the frame time each addition of the look costs."""

from __future__ import annotations

import tempfile
from dataclasses import replace

import numpy as np
from measure import best_frame, peak_rss_mb
from reefs import baked_workspace, scale
from registry import case

SIZE = (1280, 720)
NEAR_M = 15.0  # no two individuals this close to the eye may share a mesh
MIN_PIXELS = 20  # an individual's mean colour counts when it covers this many pixels


def colour_spread(image: np.ndarray, ids) -> dict[str, float]:
    """Per species seen: the standard deviation (0-255, over R, G, B averaged) of the mean
    colour of its individuals' pixels, over individuals of MIN_PIXELS pixels or more."""
    ind = ids.individual.ravel()
    keep = ind >= 0
    rgb = image.reshape(-1, image.shape[-1])[keep, :3].astype(np.float64)
    _rows, first, which = np.unique(ind[keep], return_index=True, return_inverse=True)
    count = np.bincount(which)
    mean = np.stack([np.bincount(which, rgb[:, c]) for c in range(3)], 1) / count[:, None]
    species = ids.species.ravel()[keep][first]
    out = {}
    for k in np.unique(species).tolist():
        sel = (species == k) & (count >= MIN_PIXELS)
        if sel.sum() >= 2:
            out[ids.legend[k]] = float(mean[sel].std(axis=0).mean())
    return out


def shared_meshes(reef, eye, near_m: float = NEAR_M) -> dict:
    """Individuals within ``near_m`` of the eye (horizontal distance) and the pairs of them
    that share a base mesh (same species and decoded variant)."""
    pop = reef.pop
    near = np.flatnonzero(np.hypot(pop.x - eye[0], pop.y - eye[1]) < near_m)
    keys = []
    for k, sid in enumerate(reef.species_ids):
        sel = near[pop.species[near] == k]
        if not len(sel) or sid not in reef.decoded:
            continue
        variant, _ = reef.variant_and_scale(sid)
        keys.extend((k, int(v)) for v in variant[sel].tolist())
    counts = np.unique(np.array(keys).reshape(-1, 2), axis=0, return_counts=True)[1]
    return {"near": len(near), "sharing_pairs": int((counts * (counts - 1) // 2).sum()),
            "distinct_meshes": len(counts)}


def look_costs(renderer, camera, look) -> dict:
    """Frame wall ms with everything on, then with each addition off in turn (best of 3)."""
    def ms(lk):
        first = renderer.render(camera, 0.0, lk, read_image=False).stats
        return best_frame(renderer, camera, lk, first, 2)["wall_ms"]

    full = ms(look)
    return {"full_ms": full,
            "shadows_ms": full - ms(replace(look, shadows=False)),
            "contact_ms": full - ms(replace(look, contact=False))}


def measure_views(work, size=SIZE) -> dict:
    from reefcli.gl.context import headless_context
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import ids_figures, render_ids
    from reefcli.render.look import Look
    from reefcli.render.run import visibility_m
    from reefcli.render.scene import load_reef
    from reefcli.render.views import PAPER_VIEWS, camera_from_view, ensure_views

    reef = load_reef(work)
    views = ensure_views(work, reef)
    out = {"individuals": len(reef.pop.x)}
    with headless_context() as ctx:
        renderer = Renderer(ctx, reef)
        look = Look()
        for name in PAPER_VIEWS:
            camera = camera_from_view(views[name], *size, visibility_m(look))
            frame = renderer.render(camera, 0.0, look)
            ids = render_ids(renderer, camera, look)
            fig = ids_figures(ids)
            spread = colour_spread(frame.image, ids)
            fig.pop("pixels_by_species")
            out[name] = {**fig, "colour_sd_min": min(spread.values()) if spread else 0.0,
                         "colour_sd_by_species": spread,
                         **shared_meshes(reef, views[name]["position"]),
                         **look_costs(renderer, camera, look), "gl_error": ctx.error}
        renderer.release()
    out["peak_rss_mb"] = peak_rss_mb()
    return out


@case
def look_views(quick: bool) -> dict:
    """The four views of the 128k bench reef (bake_128k's; or $REEFCLI_BENCH_WORK, e.g. the
    demo reef) at 1280x720 (quick: a small reef, 640x360): cover, species, largest share,
    colour spread, meshes shared near the eye, and the cost of shadows and contact
    occlusion."""
    with tempfile.TemporaryDirectory() as tmp:
        ws = baked_workspace(tmp, scale("128k", quick))
        return measure_views(ws, (640, 360) if quick else SIZE)
