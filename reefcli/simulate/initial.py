"""--initial: a CSV of the individuals a simulation starts from, instead of --count, read
and placed into a Simulation."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError

INITIAL_REQUIRED = ("x", "y", "species")
INITIAL_OPTIONAL = ("radius", "age")
MAX_BYTES = 256 * 2**20  # some 6 million rows
# Coordinates within 10,000 km, radii within the species schema's bound, ages in steps that
# an int32 holds with room for the run's own steps.
LIMITS = {"x": 1e7, "y": 1e7, "radius": 100.0, "age": 1_000_000}


def initial_rows(path: Path) -> int:
    """How many individuals an initial CSV holds (its non-empty lines after the header)."""
    from reefcli.io.yamlfile import read_regular_text

    try:
        lines = read_regular_text(Path(path), MAX_BYTES).splitlines()
    except ReefError as exc:  # a FIFO would block here, a device never end
        raise ReefError(f"--initial: {exc}") from None
    return max(0, sum(1 for line in lines[1:] if line.strip()))


def read_initial(path: Path, species_ids: list[str]) -> dict[str, np.ndarray]:
    """An initial population CSV: header with x, y, species (metres, species ids), and
    optionally radius (m) and age (steps). Errors name the file and line."""
    index = {s: k for k, s in enumerate(species_ids)}
    from reefcli.io.yamlfile import read_regular_text

    try:
        text = read_regular_text(Path(path), MAX_BYTES)
    except ReefError as exc:
        raise ReefError(f"--initial: {exc}") from None
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None:
        raise ReefError(f"{path}: empty file; expected a header line with x,y,species")
    header = [h.strip() for h in header]
    missing = [c for c in INITIAL_REQUIRED if c not in header]
    if missing:
        raise ReefError(f"{path}:1: missing column(s) {', '.join(missing)}; expected "
                        f"x,y,species[,radius][,age]")
    unknown = [c for c in header if c not in INITIAL_REQUIRED + INITIAL_OPTIONAL + ("id",)]
    if unknown:
        raise ReefError(f"{path}:1: unknown column(s) {', '.join(unknown)}; expected "
                        f"x,y,species[,radius][,age]")
    col = {name: header.index(name) for name in header}
    cols: dict[str, list] = {name: [] for name in INITIAL_REQUIRED + INITIAL_OPTIONAL + ("line",)}
    for line_no, row in enumerate(reader, start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise ReefError(f"{path}:{line_no}: expected {len(header)} fields, got {len(row)}")
        sp = row[col["species"]].strip()
        if sp not in index:
            raise ReefError(f"{path}:{line_no}: species: unknown species {sp!r}; known: "
                            f"{', '.join(species_ids)}")
        cols["species"].append(index[sp])
        cols["line"].append(line_no)
        for name, kind in (("x", float), ("y", float), ("radius", float), ("age", int)):
            if name not in col:
                continue
            cell = row[col[name]].strip()
            try:
                value = kind(cell)
            except ValueError:
                raise ReefError(f"{path}:{line_no}: {name}: expected "
                                f"{'a number' if kind is float else 'an integer'} "
                                f"(got {cell!r})") from None
            if not np.isfinite(value) or (name in ("radius", "age") and value < 0) \
                    or (name == "radius" and value == 0):
                raise ReefError(f"{path}:{line_no}: {name}: must be "
                                f"{'> 0' if name == 'radius' else '>= 0'} and finite "
                                f"(got {cell!r})")
            if abs(value) > LIMITS[name]:
                raise ReefError(f"{path}:{line_no}: {name}: must be at most "
                                f"{LIMITS[name]:,g} (got {cell!r})")
            cols[name].append(value)
    if not cols["x"]:
        raise ReefError(f"{path}: no individuals (only a header)")
    return {k: np.array(v) for k, v in cols.items() if v}


def seed_from_table(sim, table: dict[str, np.ndarray], source) -> None:
    """Hand-placed initial population (``--initial``); every point must be on a wet cell."""
    check_table(table, sim.table, sim.env.wet, sim.env.pixel_size, source)
    sim.place(table)


def check_table(table: dict[str, np.ndarray], t, wet: np.ndarray, pixel_size: float,
                source) -> None:
    """Every row on a wet cell of the map, every radius within its species' range."""
    species = table["species"].astype(np.int16)
    x, y = table["x"], table["y"]
    rows, cols = wet.shape
    col = np.floor(x / pixel_size).astype(np.int64)
    row = np.floor(y / pixel_size).astype(np.int64)
    inside = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
    on = inside & wet[np.clip(row, 0, rows - 1), np.clip(col, 0, cols - 1)]
    if not on.all():
        k = int(np.flatnonzero(~on)[0])
        where = "outside the depth map" if not inside[k] else "on a dry or no-data cell"
        raise ReefError(f"{source}:{int(table['line'][k])}: x,y = {x[k]:g},{y[k]:g} is {where} "
                        f"(map extent {cols * pixel_size:g} x {rows * pixel_size:g} m)")
    radius = table.get("radius")
    if radius is not None:
        lo, hi = t.min_radius[species], t.max_radius[species]
        bad = (radius < lo) | (radius > hi)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ReefError(f"{source}:{int(table['line'][k])}: radius: {t.ids[species[k]]} "
                            f"radius must lie in [{lo[k]:g}, {hi[k]:g}] m (min_radius_m, "
                            f"max_radius_m; got {radius[k]:g})")
