"""One species on the GPU for the frame: its base-mesh buffers (reefcli/render/meshes.py), its
skin's parameter map and albedo as textures, and the material uniforms the base programs
read."""

from __future__ import annotations

import numpy as np

from reefcli.gl.programs import set_uniforms
from reefcli.render.meshes import SpeciesBuffers, species_geometry
from reefcli.render.scene import ReefData

GL_SRGB8 = 0x8C41


class SpeciesDraw:
    """A species' buffers, maps and material uniforms."""

    def __init__(self, ctx, reef: ReefData, sid: str, members_by_batch: dict, program,
                 geometry_cache: dict | None = None, geometry_store=None):
        """``geometry_cache`` (a dict kept between renderers) and ``geometry_store`` (a
        reefcli.render.geometry_store.GeometryStore on disk) hold geometry built before,
        by the key of what it was built from."""
        import moderngl

        self.sid = sid
        self.reef_arrays = reef.decoded[sid]
        self.geom = geom = cached_geometry(reef, sid, members_by_batch, geometry_cache,
                                           geometry_store)
        tints = reef.tints()[geom.individual] if len(geom.individual) else None
        self.buffers = SpeciesBuffers(ctx, self.geom, *program, tints=tints)
        skin = reef.skins.get(sid)
        look = reef.looks.get(sid)
        if skin is not None and skin.param is not None:
            p = np.ascontiguousarray(skin.param, dtype=np.float16)
            self.param = ctx.texture((p.shape[1], p.shape[0]), 4, p.tobytes(), dtype="f2")
            self.repeat = tuple(float(r) for r in skin.uv_repeat)
            self.height_max = skin.height_max
        else:
            self.param = ctx.texture((1, 1), 4, np.zeros(4, np.float16).tobytes(), dtype="f2")
            self.repeat, self.height_max = (1.0, 1.0), 0.0
        if skin is not None and skin.albedo is not None:
            a = np.ascontiguousarray(skin.albedo, dtype=np.uint8)
            # sRGB texels decoded by the sampler (before filtering, as it should be; and no
            # per-fragment pow).
            self.albedo = ctx.texture((a.shape[1], a.shape[0]), 3, a.tobytes(),
                                      internal_format=GL_SRGB8)
            self.albedo.build_mipmaps()
            self.albedo.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            self.color = (1.0, 1.0, 1.0)
        else:
            self.albedo = ctx.texture((1, 1), 3, bytes([255, 255, 255]))
            self.color = look.color if look else (0.6, 0.6, 0.6)
        for tex in (self.param, self.albedo):
            tex.repeat_x = tex.repeat_y = True
        self.param.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.roughness = look.roughness if look else 0.6
        self.swim = None  # base.glsl's u_swim while the dynamics moves this species' fish
        # turf and crusts lie on the bed and follow its relief (base.glsl, drape)
        layer = dict(zip(reef.species_ids, reef.layers(), strict=True)).get(sid)
        self.drape = 1.0 if layer == "substrate" else 0.0

    @property
    def nbytes(self) -> int:
        return self.buffers.nbytes + self.param.size[0] * self.param.size[1] * 8 + \
            self.albedo.size[0] * self.albedo.size[1] * 4

    def uniforms(self, program, expand: bool) -> None:
        self.param.use(2)
        self.albedo.use(3)
        set_uniforms(program, u_param=2, u_albedo=3, u_repeat=self.repeat,
                     u_albedo_repeat=self.repeat, u_disp_scale=1.0 if expand else 0.0,
                     u_height_max=self.height_max, u_color=self.color,
                     u_roughness=self.roughness,
                     u_geom_normal=0.5 if (expand and self.height_max > 0) else 0.0,
                     u_swim=self.swim or (0.0, 0.0, 0.0, 0.0), u_drape=self.drape)

    def release(self) -> None:
        self.buffers.release()
        self.param.release()
        self.albedo.release()


def cached_geometry(reef: ReefData, sid: str, members_by_batch: dict,
                    geometry_cache: dict | None = None, geometry_store=None):
    """The species' SpeciesGeometry: from ``geometry_cache`` (a dict kept between
    renderers, one entry per species, the latest) or ``geometry_store`` (on disk) when one
    holds it by the key of what it was built from, else built and put into both."""
    variant, scale = reef.variant_and_scale(sid)
    geom = key = None
    if geometry_cache is not None or geometry_store is not None:
        key = geometry_key(reef, sid, members_by_batch, variant, scale)
        geom = geometry_cache.get(key) if geometry_cache is not None else None
        if geom is None and geometry_store is not None:
            geom = geometry_store.get(sid, key[1])
    if geom is None:
        geom = species_geometry(sid, reef.decoded[sid], members_by_batch, reef.pop,
                                np.asarray(reef.z), variant, scale)
        if geometry_store is not None:
            geometry_store.put(sid, key[1], geom)
    if geometry_cache is not None and key not in geometry_cache:
        for old in [k for k in list(geometry_cache) if k[0] == sid]:
            geometry_cache.pop(old, None)  # one entry per species: the latest
        geometry_cache[key] = geom
    return geom


def geometry_key(reef: ReefData, sid: str, members_by_batch: dict, variant: np.ndarray,
                 scale: np.ndarray) -> tuple[str, str]:
    """What species_geometry reads, hashed: the species' decoded arrays and its members'
    batches, places, variants and scales."""
    import hashlib

    h = hashlib.blake2b(digest_size=16)
    for name in sorted(reef.decoded[sid]):
        a = np.ascontiguousarray(reef.decoded[sid][name])
        h.update(name.encode() + str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    for b in sorted(members_by_batch):
        m = np.asarray(members_by_batch[b], np.int64)
        h.update(np.int64(b).tobytes() + m.tobytes())
        for column in (reef.pop.x, reef.pop.y, reef.pop.yaw, np.asarray(reef.z), variant,
                       scale):
            h.update(np.ascontiguousarray(np.asarray(column)[m]).tobytes())
    return sid, h.hexdigest()
