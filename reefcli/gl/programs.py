"""The shader loader and the per-context program cache.

One ``.glsl`` file per program; its stages are selected by ``#define VERTEX_SHADER`` (etc.)
inserted after ``#version 430 core``, followed by the variant's own ``#define``s.
``#include "name.glsl"`` pulls in ``shaders/include/name.glsl`` wherever it appears; the
include files carry their own ``#ifndef`` guards, so that an include inside one stage's
``#ifdef`` section does not hide it from another stage. A circular include is an error. Every
file gets a ``#line 1 <k>`` so the driver's log names source string k; the error message maps
k back to the file.

    prog = load_program(ctx, "base", {"LOD_FADE": 1}, stages=BASE_STAGES)

load_program compiles each variant (file, defines, stages, varyings) once per context and
returns the same program when asked again. The cache owns its programs: callers do not
release them; they go with the context. It is stored on the context object itself, so it
lives exactly as long as the context does (a dictionary keyed by context would hold every
context through its programs, which reference it). Like every GL object, a cached program
works while its context is the current one: ask with the context the GL calls go to.
compile_program builds a fresh program that the caller owns and releases.

The files come from the bundled ``shaders/`` folder, or from the folder ``use_shader_dir``
gives a context (the preview's ``--shaders``); ``recompile_programs`` compiles every cached
variant again from the files as they are now, all or none (the last good ones stay).
"""

from __future__ import annotations

import re
from pathlib import Path

from reefcli.data import data_dir
from reefcli.errors import ReefError

GLSL_VERSION = "#version 430 core"
# Stage macro -> moderngl.Context.program keyword.
STAGES = {
    "VERTEX_SHADER": "vertex_shader",
    "TESS_CONTROL_SHADER": "tess_control_shader",
    "TESS_EVALUATION_SHADER": "tess_evaluation_shader",
    "GEOMETRY_SHADER": "geometry_shader",
    "FRAGMENT_SHADER": "fragment_shader",
}
COMPUTE = "COMPUTE_SHADER"
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')
_CACHE_ATTRIBUTE = "_reefcli_programs"
_FOLDER_ATTRIBUTE = "_reefcli_shader_dir"
_LOG_PLACE = re.compile(r"\b(\d+):(\d+)\((\d+)\)")  # Mesa's "source:line(column)"


def use_shader_dir(ctx, folder: Path | None) -> None:
    """Read this context's programs from ``folder`` (None: the bundled shaders)."""
    setattr(ctx, _FOLDER_ATTRIBUTE, None if folder is None else Path(folder))


def shader_dir(ctx=None) -> Path:
    folder = getattr(ctx, _FOLDER_ATTRIBUTE, None) if ctx is not None else None
    return folder if folder is not None else data_dir("shaders")


def shader_path(name: str, folder: Path | None = None) -> Path:
    path = (folder if folder is not None else data_dir("shaders")) / f"{name}.glsl"
    if not path.is_file():
        raise ReefError(f"{path}: no such shader program")
    return path


def stages_of(source: str) -> list[str]:
    """The stage macros a program file uses (its ``#ifdef``/``#if defined`` sections)."""
    found = [m for m in (*STAGES, COMPUTE) if re.search(rf"\b{m}\b", source)]
    if COMPUTE in found and len(found) > 1:
        raise ReefError("a compute program cannot have other stages")
    return found


def preprocess(path: Path, stage: str, defines: dict | None = None) -> tuple[str, list[Path]]:
    """The full source of one stage and the files in source-string order (index = k).
    Includes come from the ``include`` folder beside ``path``."""
    files: list[Path] = [path]
    head = [GLSL_VERSION, f"#define {stage}"]
    head += [f"#define {k} {_glsl_value(v)}" for k, v in (defines or {}).items()]
    body = _expand(path, files, [path], path.parent / "include")
    return "\n".join(head) + "\n#line 1 0\n" + body, files


def _glsl_value(value) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value) if "e" not in repr(value) else f"{value:.9f}"
    return str(value)


def _expand(path: Path, files: list[Path], chain: list[Path], include_dir: Path) -> str:
    index = files.index(path)
    out = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        match = _INCLUDE.match(line)
        if not match:
            out.append(line)
            continue
        target = (include_dir / match.group(1)).resolve()
        if not target.is_file():
            raise ReefError(f"{path}:{number}: #include \"{match.group(1)}\": no such file in "
                            f"{include_dir}")
        if target in chain:
            raise ReefError(f"{path}:{number}: circular #include of {target.name} "
                            f"({' -> '.join(p.name for p in [*chain, target])})")
        if target not in files:
            files.append(target)
        out.append(f"#line 1 {files.index(target)}")
        out.append(_expand(target, files, [*chain, target], include_dir))
        out.append(f"#line {number + 1} {index}")
    return "\n".join(out)


def compile_program(ctx, name: str, defines: dict | None = None, varyings=None, *,
                    stages: tuple[str, ...] | None = None):
    """Compile and link ``shaders/<name>.glsl``: a new moderngl Program, or a ComputeShader
    for a compute file, that the caller releases. ``stages`` restricts which stage sections
    are compiled (e.g. no fragment stage for transform feedback). Errors raise ReefError
    naming the file and the log."""
    import moderngl

    path = shader_path(name, shader_dir(ctx))
    found = stages_of(path.read_text(encoding="utf-8"))
    if stages is not None:
        found = [s for s in found if s in stages]
    if not found:
        raise ReefError(f"{path}: no stage sections (expected #ifdef VERTEX_SHADER, ...)")
    sources, legends = {}, {}
    for stage in found:
        sources[stage], legends[stage] = preprocess(path, stage, defines)
    try:
        if found == [COMPUTE]:
            return ctx.compute_shader(sources[COMPUTE])
        kwargs = {STAGES[s]: src for s, src in sources.items()}
        if varyings:
            kwargs["varyings"] = list(varyings)
        return ctx.program(**kwargs)
    except moderngl.Error as exc:
        lines = [line.strip() for line in str(exc).splitlines()
                 if line.strip() and not set(line.strip()) <= {"="}]
        failed = next((s for s in found if STAGES.get(s, "compute_shader") in lines), None)
        what = f"{failed.lower().removesuffix('_shader')} stage" if failed else "program"
        legend = legends[failed] if failed else legends[found[0]]
        log = " | ".join(_placed(line, legend) for line in lines
                         if line not in ("GLSL Compiler failed", "GLSL Linker failed")
                         and line not in STAGES.values())
        raise ReefError(f"{path}: {what} failed to compile or link: {log}") from None


def _placed(line: str, legend: list[Path]) -> str:
    """A driver log line with its "k:line(column)" places as "file.glsl:line:column"."""
    def name(match: re.Match) -> str:
        k = int(match.group(1))
        if k >= len(legend):
            return match.group(0)
        return f"{legend[k].name}:{match.group(2)}:{match.group(3)}"

    return _LOG_PLACE.sub(name, line)


def load_program(ctx, name: str, defines: dict | None = None, varyings=None, *,
                 stages: tuple[str, ...] | None = None):
    """compile_program's program for this variant, compiled on the first request in ``ctx``
    and the same object on every later one. It belongs to the context's cache: do not
    release it (a released one is compiled again on the next request)."""
    key = (shader_path(name, shader_dir(ctx)),
           tuple(sorted((str(k), _glsl_value(v)) for k, v in (defines or {}).items())),
           tuple(varyings) if varyings else None,
           frozenset(stages) if stages is not None else None)
    cache = getattr(ctx, _CACHE_ATTRIBUTE, None)
    if cache is None:
        cache = {}
        setattr(ctx, _CACHE_ATTRIBUTE, cache)
    prog = cache.get(key)
    if prog is None or _released(prog):
        prog = cache[key] = compile_program(ctx, name, defines, varyings, stages=stages)
    return prog


def recompile_programs(ctx) -> int:
    """Every program in the context's cache compiled again from its files as they are now.
    All or none: on the first error (ReefError naming file:line) the cache keeps the
    programs it had; otherwise the new programs replace them and the old ones are released
    (the objects built on them, vertex arrays, must be made again). Returns how many."""
    cache = getattr(ctx, _CACHE_ATTRIBUTE, None) or {}
    fresh = {}
    try:
        for key in list(cache):
            path, defines, varyings, stages = key
            fresh[key] = compile_program(ctx, path.stem, dict(defines), varyings,
                                         stages=tuple(stages) if stages is not None else None)
    except ReefError:
        for prog in fresh.values():
            prog.release()
        raise
    for key, prog in fresh.items():
        old = cache[key]
        cache[key] = prog
        if not _released(old):
            old.release()
    return len(fresh)


def _released(prog) -> bool:
    import moderngl

    return isinstance(prog.mglo, moderngl.InvalidObject)


def set_uniforms(prog, **values) -> None:
    """Set uniforms by name, skipping those the driver optimised away (unused in this
    variant of the program)."""
    import numpy as np

    for name, value in values.items():
        member = prog.get(name, None)
        if member is None:
            continue
        if isinstance(value, np.ndarray):  # matrices: numpy row-major -> GLSL column-major
            data = value.T if value.ndim == 2 else value
            member.write(np.ascontiguousarray(data, dtype=np.float32).tobytes())
        else:
            member.value = value
