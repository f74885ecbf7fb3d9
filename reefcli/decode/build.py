"""Decoding one individual: grammar -> expanded word -> turtle -> one watertight base mesh,
with its soft-branch control chains and tip anchors."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reefcli import rng as rngs
from reefcli.decode.shape import Shape
from reefcli.geometry.loft import GeometryError
from reefcli.geometry.mesh import BaseMesh
from reefcli.geometry.union import unite
from reefcli.grammar.errors import GrammarError
from reefcli.grammar.turtle import Turtle

RNG_PURPOSE = "decode"


@dataclass
class Decoded:
    mesh: BaseMesh
    chains: list[np.ndarray]  # each (n, 3), base to tip
    chain_kinds: list[str]  # "branch": inside the mesh; "tip": along a tip anchor
    tip_position: np.ndarray  # (k, 3)
    tip_direction: np.ndarray  # (k, 3) unit, outward
    tip_scale: np.ndarray  # (k,)
    tip_kind: list[str]


def _visible_tips(mesh, tips, chains):
    """Drop tip anchors that the union buried (a twig ending inside a crossing branch of a
    sea-fan net, a polyp pressed into a neighbour): a short step along the tip's direction
    must leave the body. Their soft-tip chains go with them."""
    if not tips:
        return tips, chains
    direction = np.array([t.direction for t in tips])
    probe = np.array([t.position for t in tips]) + 0.01 * np.maximum(
        [t.scale for t in tips], 1e-4)[:, None] * direction
    keep = mesh.outside(probe, direction)
    new_index = np.cumsum(keep) - 1
    kept = [t for t, k in zip(tips, keep, strict=True) if k]
    chains = [(c, kind, int(new_index[i]) if i >= 0 else -1) for c, kind, i in chains
              if i < 0 or keep[i]]
    return kept, chains


def decode_one(shape: Shape, individual: dict, seed: int) -> Decoded:
    """``individual``: id, radius, vigor, age. Its draws come from its own generator, seeded
    from the user's seed and its id, so it decodes the same whoever else is in the reef."""
    grammar = shape.grammar
    gen = rngs.individual(seed, RNG_PURPOSE, int(individual["id"]))
    scope = grammar.scope({"radius": float(individual["radius"]),
                           "vigor": float(individual["vigor"]),
                           "age": int(individual["age"]), "seed": int(individual["id"])},
                          overrides=shape.values, rng=gen)
    try:
        word = grammar.expand(scope)
        build = Turtle(gen, grammar.program.path, grammar.program.source, 8).run(word)
    except GrammarError as exc:
        # the grammar's line, and the species file whose values it was running with
        raise GrammarError(f"{exc}\n  (decoding individual {individual['id']} of "
                           f"{shape.species.id}, {shape.source or 'its species file'})") \
            from None
    if not build.parts:
        raise GrammarError(f"{grammar.program.path}: individual {individual['id']} "
                           f"({shape.species.id}) has no parts: the word draws nothing")
    try:
        mesh = unite(build.parts)
    except GeometryError as exc:  # parts the species' values made degenerate or enormous
        raise GrammarError(f"{grammar.program.path}: individual {individual['id']} of "
                           f"{shape.species.id} ({shape.source or 'its species file'}): "
                           f"{exc}") from None
    budget = grammar.budgets(scope)["triangles"]
    if len(mesh.triangles) > budget:
        raise GrammarError(f"{grammar.program.path}: individual {individual['id']} "
                           f"({shape.species.id}) has {len(mesh.triangles)} triangles, over "
                           f"the grammar's budget of {budget}")
    tips, chains = _visible_tips(mesh, build.tips, build.chains)
    return Decoded(
        mesh=mesh,
        chains=[c for c, _k, _t in chains], chain_kinds=[k for _c, k, _t in chains],
        tip_position=np.array([t.position for t in tips], dtype=np.float32).reshape(-1, 3),
        tip_direction=np.array([t.direction for t in tips], dtype=np.float32).reshape(-1, 3),
        tip_scale=np.array([t.scale for t in tips], dtype=np.float32),
        tip_kind=[t.kind for t in tips])
