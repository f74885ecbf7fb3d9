"""Named views of a workspace, stored in WORK/views.json (reefcli/formats/views.py). The
paper's four (Fig. 13, Table 1)
always exist: `seabed-1` and `seabed-2` (close over the two busiest patches of the reef),
`clownfish` (beside the largest host anemone, Heteractis or Amphiprion, if the reef has one)
and `floating` (high above the reef, looking down across it). Missing ones are chosen from the
population and the depth map and written back, so a view stays put between renders; edit the
file to move one or add more.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.formats.views import read_views, stored_population, write_views
from reefcli.render.camera import Camera

PAPER_VIEWS = ("seabed-1", "seabed-2", "clownfish", "floating")
CELL_M = 8.0  # grid over which the busiest patches are found
SURFACE_CLEARANCE_M = 0.3  # a camera stays this far below the surface
FLOAT_HEIGHT_M = 7.0  # the floating view's height over the bed (the paper's: above the reef)
FLOAT_PITCH_DEG = 40.0  # and how far it looks down
FLOAT_TURNS_DEG = (0.0, 35.0, -35.0, 180.0)  # from looking towards the middle of the map
# The seabed views are chosen among the CANDIDATE_CELLS richest cells, each looked at along
# the slope's contour turned by TURNS_DEG (a 2 m mound a metre in front of the lens would
# fill the frame one way and not another), by what the view would show.
CANDIDATE_CELLS = 12
TURNS_DEG = (0.0, 180.0, 35.0, -35.0, 145.0, -145.0)
MAX_SHARE = 0.45  # a view where one species would take more of the covered pixels scores half
# (back from the cell's centre, height over the bed, degrees down, the contour's other way)
SEABED_FRAMING = ((4.5, 1.5, 18.0, False), (5.0, 1.8, 20.0, True))


def parse_camera(text: str) -> dict:
    """``x,y,z,yaw,pitch,fov`` -> a view dict (fov optional, default 60)."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (5, 6):
        raise ReefError(f"--camera {text!r}: expected x,y,z,yaw,pitch[,fov] (metres, degrees)")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ReefError(f"--camera {text!r}: every field must be a number "
                        f"(x,y,z,yaw,pitch[,fov])") from None
    if not all(math.isfinite(v) for v in values):
        raise ReefError(f"--camera {text!r}: fields must be finite numbers")
    fov = values[5] if len(values) == 6 else 60.0
    if not 1.0 <= fov <= 170.0:
        raise ReefError(f"--camera {text!r}: fov {fov} must be between 1 and 170 degrees")
    if not -90.0 <= values[4] <= 90.0:
        raise ReefError(f"--camera {text!r}: pitch {values[4]} must be between -90 and 90")
    return {"position": values[:3], "yaw": values[3], "pitch": values[4], "fov": fov}


def camera_from_view(view: dict, width: int, height: int, far: float = 2000.0) -> Camera:
    return Camera(tuple(float(v) for v in view["position"]), float(view["yaw"]),
                  float(view["pitch"]), float(view.get("fov", 60.0)), width, height, far=far)


def ensure_views(work: Path, reef, require: str | None = None) -> dict[str, dict]:
    """The workspace's views with the paper's four filled in (and written back when any was
    missing). Views chosen here are marked ``"auto": true`` with the population they were
    chosen for; after a new simulation they are chosen again, while views a user wrote or
    edited (no ``auto``) stay as they are. A ``require``d view that is not among them is an
    error before anything is written."""
    return _ensure(work, _population_sha(work), lambda: default_views(reef), require)


def ensure_simulated_views(work: Path) -> dict[str, dict]:
    """ensure_views before decode, on the simulated population (the file decode will read,
    by its hash): a build chooses the views first, so that decode can give the individuals
    near them meshes of their own. The population and the map are read only when a view is
    to be chosen."""
    from reefcli.formats.manifest import Workspace, file_record

    ws = Workspace(work)
    path = ws.path(ws.require("simulate")["outputs"]["population_npz"])
    return _ensure(work, file_record(path, ws.root)["sha256"],
                   lambda: default_views(_simulated_reef(ws)), None)


def _simulated_reef(ws) -> object:
    """What default_views reads of a reef, from a simulated workspace alone."""
    from types import SimpleNamespace

    from reefcli.formats.environment import read_environment
    from reefcli.formats.population import read_population
    from reefcli.render.scene import ReefData
    from reefcli.species.load import load_species_dir

    sim = ws.require("simulate")
    pop, species_ids, z = read_population(ws.path(sim["outputs"]["population_npz"]))
    env = read_environment(ws.path(sim["outputs"]["environment"]))
    by_id = {sp.id: sp for _p, sp in load_species_dir(ws.path("inputs", "species"))}
    return ReefData(decoded={}, species=[], pop=pop, species_ids=list(species_ids),
                    z=np.asarray(z), batches={},
                    depth=np.asarray(env["depth"], dtype=np.float32),
                    pixel_size=float(sim["parameters"]["pixel_size_m"]),
                    baked=SimpleNamespace(species=[by_id[s] for s in species_ids
                                                   if s in by_id]))


def ensure_tiled_views(work: Path, index, require: str | None = None) -> dict[str, dict]:
    """ensure_views for a tiled workspace (a reefcli.render.tiles.TileIndex): the paper's
    views are chosen on its most populous tile and moved into the reef's frame; they are
    chosen again after a new simulation (its build key)."""
    return _ensure(work, index.key, lambda: tiled_default_views(index), require)


def tiled_default_views(index) -> dict[str, dict]:
    """The paper's views of the most populous tile, as that tile's build chose them before
    its decode (so the individuals near them have meshes of their own), moved into the
    reef's frame."""
    tile = max(index.tiles, key=lambda t: (t.individuals, t.name))
    views = {}
    for name, view in ensure_simulated_views(tile.folder).items():
        if name in PAPER_VIEWS:
            x, y, z = view["position"]
            views[name] = {**{k: v for k, v in view.items() if k != "auto"},
                           "position": [round(x + tile.box[0], 3), round(y + tile.box[1], 3),
                                        z]}
    return views


def _ensure(work: Path, population: str | None, choose, require: str | None) -> dict:
    views = read_views(work)
    stored = stored_population(work)
    if views and stored != population:
        views = {name: v for name, v in views.items() if not v.get("auto")}
    missing = [name for name in PAPER_VIEWS if name not in views]
    if missing or (views and stored != population):
        chosen = choose()
        for name in missing:
            views[name] = {**chosen[name], "auto": True}
        if require is None or require in views:
            write_views(work, population, views)
    if require is not None and require not in views:
        raise ReefError(f"--view {require!r}: no such view in {Path(work) / 'views.json'} "
                        f"(it has {', '.join(sorted(views))})")
    return views


def _population_sha(work: Path) -> str | None:
    """The hash of the population decode read (the reef the views were chosen on)."""
    from reefcli.formats.manifest import Workspace

    entry = Workspace(work).manifest().get("stages", {}).get("decode") or {}
    return (entry.get("inputs", {}).get("population") or {}).get("sha256")


# -- choosing the paper's views ---------------------------------------------------------------
def _seabed(reef, x: float, y: float) -> float:
    from reefcli.terrain.depth import seabed_depth, seabed_z

    return float(seabed_z(seabed_depth(reef.depth), reef.pixel_size, np.array([x]),
                          np.array([y]))[0])


def _below_surface(z: float) -> float:
    return min(z, -SURFACE_CLEARANCE_M)


def busiest_cells(reef, count: int = 2, min_apart_m: float = 40.0) -> list[tuple[float, float]]:
    """Centres of the grid cells with the most individuals, at least ``min_apart_m`` apart
    (fewer when the reef is small)."""
    return _top_cells(reef, _cell_counts(reef)[0].sum(axis=0), count, min_apart_m)


def richest_cells(reef, count: int = 2, min_apart_m: float = 40.0,
                  depth_m: tuple[float, float] = (5.0, 15.0)) -> list[tuple[float, float]]:
    """Centres of the cells richest in sealife at moderate depth: the effective number of
    species (exp of the Shannon entropy, so one dominant species scores low) times log(1 +
    individuals) times the share of the cell their discs cover, among cells whose bed lies
    within ``depth_m``. Deep fore-reef cells, where
    a few barrel sponges dominate and red light is gone, read as silhouettes; the paper's
    seabed views show a diverse mid-depth patch. Widens the depth band when no cell fits."""
    counts, xc, yc = _cell_counts(reef)
    total = counts.sum(axis=0)
    share = counts / np.maximum(total, 1)[None]
    with np.errstate(divide="ignore", invalid="ignore"):
        entropy = -np.where(share > 0, share * np.log(share), 0.0).sum(axis=0)
    score = np.exp(entropy) * np.log1p(total) * (total >= 5) * _cell_cover(reef, counts.shape[1:])
    gx, gy = np.meshgrid(xc, yc, indexing="ij")
    from reefcli.terrain.depth import seabed_depth, seabed_z

    depth = -seabed_z(seabed_depth(reef.depth), reef.pixel_size, gx.ravel(),
                      gy.ravel()).reshape(gx.shape)
    lo, hi = depth_m
    for widen in (0.0, 5.0, 15.0, np.inf):
        inside = (depth >= lo - min(widen, lo)) & (depth <= hi + widen)
        if (score * inside).max() > 0:
            return _top_cells(reef, score * inside, count, min_apart_m)
    return busiest_cells(reef, count, min_apart_m)


def _cell_cover(reef, shape) -> np.ndarray:
    """Per CELL_M cell: the share of its area the individuals' discs cover, at most 1 (a
    patch of sealife, not a few colonies on sand), 0 within CELL_M of the map's edge, where
    a camera would stand off the map."""
    pop = reef.pop
    rows, cols = reef.depth.shape
    w, h = cols * reef.pixel_size, rows * reef.pixel_size
    area = np.histogram2d(pop.x, pop.y, bins=shape, range=((0, w), (0, h)),
                          weights=np.pi * np.asarray(pop.radius, np.float64) ** 2)[0]
    cover = np.minimum(area / ((w / shape[0]) * (h / shape[1])), 1.0)
    if min(shape) > 2:
        cover[[0, -1], :] = 0.0
        cover[:, [0, -1]] = 0.0
    return cover


def _cell_counts(reef):
    """Individuals per species per CELL_M cell: (species, nx, ny) and the cell centres."""
    pop = reef.pop
    rows, cols = reef.depth.shape
    w, h = cols * reef.pixel_size, rows * reef.pixel_size
    nx, ny = max(1, int(w // CELL_M)), max(1, int(h // CELL_M))
    n_species = int(pop.species.max()) + 1 if len(pop.species) else 1
    counts = np.zeros((n_species, nx, ny))
    for k in range(n_species):
        sel = pop.species == k
        counts[k] = np.histogram2d(pop.x[sel], pop.y[sel], bins=(nx, ny),
                                   range=((0, w), (0, h)))[0]
    xe, ye = np.linspace(0, w, nx + 1), np.linspace(0, h, ny + 1)
    return counts, (xe[:-1] + xe[1:]) / 2, (ye[:-1] + ye[1:]) / 2


def _top_cells(reef, score, count: int, min_apart_m: float) -> list[tuple[float, float]]:
    rows, cols = reef.depth.shape
    w, h = cols * reef.pixel_size, rows * reef.pixel_size
    nx, ny = score.shape
    order = np.argsort(-score, axis=None, kind="stable")
    out = []
    apart = min(min_apart_m, 0.25 * max(w, h))
    for flat in order.tolist():
        i, j = np.unravel_index(flat, score.shape)
        c = ((i + 0.5) * w / nx, (j + 0.5) * h / ny)
        if all(math.dist(c, o) >= apart for o in out):
            out.append((float(c[0]), float(c[1])))
        if len(out) == count:
            break
    while len(out) < count:
        out.append((w / 2, h / 2))
    return out


def _look_at(eye, target) -> tuple[float, float]:
    d = np.asarray(target, float) - np.asarray(eye, float)
    yaw = math.degrees(math.atan2(d[1], d[0]))
    pitch = math.degrees(math.atan2(d[2], math.hypot(d[0], d[1])))
    return yaw, pitch


def contour_yaw(reef, centre, flip: bool = False) -> float:
    """Direction (degrees) along the depth contour at ``centre``: looking along it the bed
    neither falls away nor rises into the view (the slope's gradient turned by 90 degrees)."""
    step = max(2.0 * reef.pixel_size, 1.0)
    gx = _seabed(reef, centre[0] + step, centre[1]) - _seabed(reef, centre[0] - step, centre[1])
    gy = _seabed(reef, centre[0], centre[1] + step) - _seabed(reef, centre[0], centre[1] - step)
    if math.hypot(gx, gy) < 1e-6:
        return 35.0 + (180.0 if flip else 0.0)
    yaw = math.degrees(math.atan2(gy, gx)) + 90.0
    return yaw + (180.0 if flip else 0.0)


def _seabed_view(reef, centre, yaw_deg: float, back_m: float, height_m: float,
                 pitch_deg: float) -> dict:
    """Standing ``back_m`` from ``centre`` against ``yaw_deg``, ``height_m`` over the bed,
    looking along ``yaw_deg`` tilted down by ``pitch_deg``."""
    yaw = math.radians(yaw_deg)
    ex, ey = centre[0] - back_m * math.cos(yaw), centre[1] - back_m * math.sin(yaw)
    ez = _below_surface(max(_seabed(reef, ex, ey), _seabed(reef, *centre)) + height_m)
    return {"position": [round(ex, 3), round(ey, 3), round(ez, 3)],
            "yaw": round(math.degrees(math.atan2(math.sin(yaw), math.cos(yaw))), 2),
            "pitch": -pitch_deg, "fov": 60.0}


class _Chooser:
    """Candidate views scored by the reef's estimate (reefcli/render/view_estimate.py): the
    effective number of species of its covered pixels times its cover, halved when one
    species would take more than MAX_SHARE of them."""

    def __init__(self, reef, candidates: int):
        from reefcli.render.view_estimate import ViewEstimate

        self.est = ViewEstimate.of_reef(reef)
        self.cells = richest_cells(reef, candidates, min_apart_m=CELL_M)

    def score(self, view: dict) -> float:
        f = self.est.figures(view)
        return f["score"] * (0.5 if f["largest_share"] > MAX_SHARE else 1.0)

    def best(self, views) -> tuple | None:
        """The best of ``views`` ((cell, view) pairs), or None for none."""
        scored = [(self.score(v), k, c, v) for k, (c, v) in enumerate(views)]
        return max(scored)[2:] if scored else None


def seabed_pair(reef, candidates: int = CANDIDATE_CELLS, chooser=None) -> list[tuple]:
    """The two seabed views, (cell, view) each: the best by _Chooser among the
    ``candidates`` richest cells (richest_cells), each seen along its contour turned by
    TURNS_DEG. The second stands at least 40 m from the first."""
    chooser = chooser or _Chooser(reef, candidates)
    rows, cols = reef.depth.shape
    apart = min(40.0, 0.25 * max(rows, cols) * reef.pixel_size)
    out: list[tuple] = []
    for back, height, pitch, flip in SEABED_FRAMING:
        far = [c for c in chooser.cells if all(math.dist(c, o[0]) >= apart for o in out)]
        best = chooser.best(
            (c, _seabed_view(reef, c, contour_yaw(reef, c, flip=flip) + turn, back, height,
                             pitch)) for c in far for turn in TURNS_DEG)
        if best is None:  # a reef too small for two cells apart: the first cell again
            c = chooser.cells[0]
            best = (c, _seabed_view(reef, c, contour_yaw(reef, c, flip=flip) + 180.0, back,
                                    height, pitch))
        out.append(best)
    return out


def floating_view(reef, centre, yaw_deg: float) -> dict:
    """FLOAT_HEIGHT_M over the bed (less in shallow water), FLOAT_PITCH_DEG down, placed so
    the view's centre falls on ``centre`` with the reef beyond it filling the top of the
    frame."""
    bed = _seabed(reef, *centre)
    height = min(FLOAT_HEIGHT_M, max(1.0, -bed - SURFACE_CLEARANCE_M))
    back = height / math.tan(math.radians(FLOAT_PITCH_DEG))
    ex = centre[0] - back * math.cos(math.radians(yaw_deg))
    ey = centre[1] - back * math.sin(math.radians(yaw_deg))
    ez = _below_surface(max(bed, _seabed(reef, ex, ey)) + height)
    return {"position": [round(ex, 3), round(ey, 3), round(ez, 3)],
            "yaw": round(yaw_deg, 2), "pitch": -FLOAT_PITCH_DEG, "fov": 65.0}


def default_views(reef) -> dict[str, dict]:
    rows, cols = reef.depth.shape
    w, h = cols * reef.pixel_size, rows * reef.pixel_size
    chooser = _Chooser(reef, CANDIDATE_CELLS)
    (c1, v1), (_c2, v2) = seabed_pair(reef, chooser=chooser)
    views = {"seabed-1": v1, "seabed-2": v2}
    host = reef.clownfish_host()
    if host is not None:
        pop = reef.pop
        r = float(pop.radius[host])
        target = (float(pop.x[host]), float(pop.y[host]), float(reef.z[host]) + 0.4 * r)
        back = max(0.9, 2.4 * r)  # close: the paper's clown fish in its giant anemone
        yaw = 200.0
        ex = target[0] - back * math.cos(math.radians(yaw))
        ey = target[1] - back * math.sin(math.radians(yaw))
        ez = _below_surface(max(target[2] + 0.6 * back, _seabed(reef, ex, ey) + 0.5))
        y, p = _look_at((ex, ey, ez), target)
        views["clownfish"] = {"position": [round(ex, 3), round(ey, 3), round(ez, 3)],
                              "yaw": round(y, 2), "pitch": round(p, 2), "fov": 55.0}
    else:  # no host anemone: close over the busiest patch instead
        views["clownfish"] = _seabed_view(reef, c1, contour_yaw(reef, c1) + 90.0, 2.5, 1.2,
                                          25.0)
    # Floating: over the candidate cell, looking towards the middle of the map (across the
    # reef) or turned from it, that the estimate says shows the most.
    def towards_middle(c) -> float:
        away = np.subtract((w / 2, h / 2), c)
        return math.degrees(math.atan2(away[1], away[0])) if np.hypot(*away) > 1.0 else 45.0

    views["floating"] = chooser.best(
        (c, floating_view(reef, c, towards_middle(c) + turn))
        for c in chooser.cells for turn in FLOAT_TURNS_DEG)[1]
    return views
