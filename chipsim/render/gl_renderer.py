"""OpenGL renderers: the GLSL point-sprite renderer (GL 2.1 + GLSL 1.20) and how one is chosen.

The seed (6.1.1, 6.2.1) tried a GL 2.1 shader renderer first and fell back to a GL 1.4
fixed-function one when the context lacked it; so does ``choose_renderer``. Renderers draw into
whatever framebuffer is bound in the current context (a QOpenGLWidget's, or an offscreen
pbuffer): they need a current context and know nothing of Qt.

Data flow (DESIGN.md rule 6; pyqtgraph's GLScatterPlotItem): ``set_data(RenderData)`` only
stores the arrays and sets a dirty flag; ``draw`` uploads them to vertex buffer objects, which
are reallocated only when their size grows. Sprites are sized by the formula in
``chipsim.render.camera`` so a particle is drawn with its true radius in world space; the
fragment shader shades a lit pseudo-sphere and writes the sphere surface depth. Rigid surfaces
and symmetry planes are triangles with a two-sided headlight (``mesh.vert``/``mesh.frag``):
the opaque ones first, the translucent planes last without depth writes.
"""

from __future__ import annotations

import ctypes
import os
import re
from importlib import resources
from pathlib import Path

import numpy as np

from chipsim.errors import ChipSimError

#: shader sources (GLSL 1.20) are package data in ``chipsim/render/shaders`` (so a wheel carries
#: them); the environment variable CHIPSIM_SHADERS names another folder to read them from
SHADER_ENV = "CHIPSIM_SHADERS"
RENDERERS = ("modern", "legacy")


class RendererError(ChipSimError):
    """The OpenGL context cannot run the requested renderer."""


def gl_info() -> dict:
    """Version, GLSL version, renderer and vendor strings of the current context."""
    from OpenGL import GL

    def string(name):
        try:
            s = GL.glGetString(name)
        except Exception:                                   # noqa: BLE001 (GL 1.x: no GLSL)
            return ""
        return s.decode(errors="replace") if isinstance(s, bytes) else (s or "")

    version = string(GL.GL_VERSION)
    try:
        glsl = string(GL.GL_SHADING_LANGUAGE_VERSION)
    except AttributeError:
        glsl = ""
    try:
        GL.glGetError()                         # clear an INVALID_ENUM from a GL 1.x context
    except Exception:                                       # noqa: BLE001
        pass
    return {"version": version, "version_tuple": parse_version(version), "glsl": glsl,
            "glsl_tuple": parse_version(glsl), "renderer": string(GL.GL_RENDERER),
            "vendor": string(GL.GL_VENDOR)}


def parse_version(text: str) -> tuple[int, int]:
    """(major, minor) from a GL version string ("4.5 (Compatibility Profile) Mesa ...")."""
    m = re.search(r"(\d+)\.(\d+)", text or "")
    return (int(m.group(1)), int(m.group(2))) if m else (0, 0)


def choose_renderer(info: dict, requested: str = "auto") -> str:
    """"modern" when the context has GL 2.1 and GLSL 1.20, else "legacy" (seed 6.1.1).

    ``requested`` "modern" on a context without them raises :class:`RendererError`.
    """
    capable = info["version_tuple"] >= (2, 1) and info["glsl_tuple"] >= (1, 20)
    if requested == "legacy":
        return "legacy"
    if requested == "modern":
        if not capable:
            raise RendererError(f"the modern renderer needs OpenGL 2.1 and GLSL 1.20; this "
                                f"context has OpenGL {info['version'] or '?'} and GLSL "
                                f"{info['glsl'] or 'none'} ({info['renderer']}); "
                                f"use --renderer legacy")
        return "modern"
    if requested != "auto":
        raise RendererError(f"unknown renderer {requested!r}; choose auto, modern or legacy")
    return "modern" if capable else "legacy"


def create_renderer(kind: str):
    """A renderer instance of ``kind`` ("modern" or "legacy"); call ``initialize`` with a
    current context."""
    if kind == "modern":
        return ModernRenderer()
    if kind == "legacy":
        from chipsim.render.legacy_renderer import LegacyRenderer
        return LegacyRenderer()
    raise RendererError(f"unknown renderer {kind!r}; choose modern or legacy")


def initialize_renderer(requested: str = "auto"):
    """Choose, create and initialise a renderer in the current context.

    "auto" falls back to the legacy renderer when shader compilation fails (seed 6.1.1).
    Returns ``(renderer, info, note)``; ``note`` says why the fallback happened, if it did.
    """
    info = gl_info()
    kind = choose_renderer(info, requested)
    renderer = create_renderer(kind)
    note = "" if kind == "modern" or requested == "legacy" else (
        f"OpenGL {info['version'] or '?'} / GLSL {info['glsl'] or 'none'}: no GL 2.1 + GLSL "
        "1.20, using the legacy (GL 1.4) renderer")
    try:
        renderer.initialize()
    except RendererError as err:
        if requested != "auto" or kind == "legacy":
            raise
        renderer = create_renderer("legacy")
        renderer.initialize()
        note = f"shader renderer failed ({err}); using the legacy (GL 1.4) renderer"
    return renderer, info, note


def max_point_size() -> float:
    """Largest point size [px] the context draws (sprites bigger than this are clamped)."""
    from OpenGL import GL
    try:
        lo_hi = GL.glGetFloatv(GL.GL_ALIASED_POINT_SIZE_RANGE)
        return float(np.asarray(lo_hi).ravel()[-1])
    except Exception:                                       # noqa: BLE001
        return 64.0


class Renderer:
    """Common part: data handling and the camera matrices.

    ``draw`` leaves the GL state as it found it where a QPainter cares (depth test off, depth
    mask on, no blending): Qt's paint engine does not reset the depth test after native
    painting, and text drawn over a frame with the depth test on is lost.
    """

    name = "base"
    supports_rings = True

    def __init__(self):
        self.data = None
        self._dirty = False
        self.max_point_size = 64.0
        self.info = {}

    def set_data(self, data) -> None:
        """Store a :class:`~chipsim.render.scene.RenderData`; uploaded by the next ``draw``."""
        self.data = data
        self._dirty = True

    @staticmethod
    def matrices(camera, width: int, height: int):
        aspect = width / max(height, 1)
        view = camera.view_matrix().astype(np.float32)
        proj = camera.projection_matrix(aspect).astype(np.float32)
        return view, proj

    def clear(self, settings, width: int, height: int) -> None:
        from OpenGL import GL
        GL.glViewport(0, 0, int(width), int(height))
        r, g, b = settings.background
        GL.glClearColor(float(r), float(g), float(b), 1.0)
        GL.glClearDepth(1.0)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)


    @staticmethod
    def restore_state() -> None:
        from OpenGL import GL
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glDisable(GL.GL_BLEND)


def _read(name: str) -> str:
    """The source of shader ``name``: from CHIPSIM_SHADERS if set, else the package data (read
    with importlib.resources, which works for a wheel, an editable install and a zip)."""
    folder = os.environ.get(SHADER_ENV)
    if folder:
        path = Path(folder) / name
        where = str(path)
    else:
        path = resources.files("chipsim.render").joinpath("shaders", name)
        where = f"chipsim/render/shaders/{name} (package data)"
    try:
        return path.read_text(encoding="utf-8")
    except OSError as err:
        raise RendererError(f"shader source {where} not readable: {err}") from None


def compile_program(vertex: str, fragment: str, attributes: dict[str, int]) -> int:
    """Compile and link a GLSL program; attribute locations are bound before linking."""
    from OpenGL import GL

    def shader(kind, source, label):
        sid = GL.glCreateShader(kind)
        GL.glShaderSource(sid, source)
        GL.glCompileShader(sid)
        if not GL.glGetShaderiv(sid, GL.GL_COMPILE_STATUS):
            log = GL.glGetShaderInfoLog(sid)
            log = log.decode(errors="replace") if isinstance(log, bytes) else str(log)
            raise RendererError(f"{label} does not compile: {log.strip()}")
        return sid

    try:
        vs = shader(GL.GL_VERTEX_SHADER, _read(vertex), vertex)
        fs = shader(GL.GL_FRAGMENT_SHADER, _read(fragment), fragment)
        prog = GL.glCreateProgram()
    except RendererError:
        raise
    except Exception as err:                                # noqa: BLE001 (no GL 2.0 entry points)
        raise RendererError(f"no GLSL support in this context: {err}") from None
    GL.glAttachShader(prog, vs)
    GL.glAttachShader(prog, fs)
    for name, loc in attributes.items():
        GL.glBindAttribLocation(prog, loc, name)
    GL.glLinkProgram(prog)
    if not GL.glGetProgramiv(prog, GL.GL_LINK_STATUS):
        log = GL.glGetProgramInfoLog(prog)
        log = log.decode(errors="replace") if isinstance(log, bytes) else str(log)
        raise RendererError(f"shader program {vertex} + {fragment} does not link: {log.strip()}")
    GL.glDeleteShader(vs)
    GL.glDeleteShader(fs)
    return prog


class _Buffer:
    """A vertex buffer object that is reallocated only when the data outgrows it."""

    def __init__(self):
        from OpenGL import GL
        self.id = int(GL.glGenBuffers(1))
        self.capacity = 0

    def upload(self, array: np.ndarray) -> None:
        from OpenGL import GL
        array = np.ascontiguousarray(array)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.id)
        if array.nbytes > self.capacity or array.nbytes < self.capacity // 4:
            GL.glBufferData(GL.GL_ARRAY_BUFFER, max(array.nbytes, 16), None, GL.GL_DYNAMIC_DRAW)
            self.capacity = max(array.nbytes, 16)
        if array.nbytes:
            GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, array.nbytes, array)

    def delete(self) -> None:
        from OpenGL import GL
        GL.glDeleteBuffers(1, [self.id])


# GL enums that core-profile headers may lack
GL_POINT_SPRITE = 0x8861
GL_VERTEX_PROGRAM_POINT_SIZE = 0x8642


class ModernRenderer(Renderer):
    """GLSL point sprites drawn as lit pseudo-spheres with the true world-space radius."""

    name = "modern"
    ATTRS = {"a_position": 0, "a_radius": 1, "a_color": 2}
    LINE_ATTRS = {"a_position": 0, "a_color": 2}
    MESH_ATTRS = {"a_position": 0, "a_normal": 1, "a_color": 2}

    def initialize(self) -> None:
        from OpenGL import GL
        self.info = gl_info()
        if choose_renderer(self.info) != "modern":
            raise RendererError(f"OpenGL {self.info['version']} lacks GL 2.1 + GLSL 1.20")
        self.sprite = compile_program("sprite.vert", "sprite.frag", self.ATTRS)
        self.line = compile_program("line.vert", "line.frag", self.LINE_ATTRS)
        self.u = {name: GL.glGetUniformLocation(self.sprite, name) for name in (
            "u_modelview", "u_projection", "u_viewport_height", "u_radius_override", "u_gamma",
            "u_mode")}
        self.ul = {name: GL.glGetUniformLocation(self.line, name) for name in (
            "u_modelview", "u_projection", "u_gamma")}
        self.mesh = compile_program("mesh.vert", "mesh.frag", self.MESH_ATTRS)
        self.um = {name: GL.glGetUniformLocation(self.mesh, name) for name in (
            "u_modelview", "u_projection", "u_gamma", "u_flat")}
        self.buf = {k: _Buffer() for k in ("pos", "radius", "color", "lpos", "lcolor", "mpos",
                                           "mnormal", "mcolor")}
        self.max_point_size = max_point_size()
        self.counts = (0, 0)
        self.mesh_counts = (0, 0)

    def _upload(self) -> None:
        d = self.data
        self.buf["pos"].upload(d.positions)
        self.buf["radius"].upload(d.radius)
        self.buf["color"].upload(d.colors)
        self.buf["lpos"].upload(d.lines)
        self.buf["lcolor"].upload(d.line_colors)
        self.counts = (d.count, int(d.lines.shape[0]))
        mesh = getattr(d, "mesh_positions", None)
        if mesh is not None and mesh.shape[0]:
            self.buf["mpos"].upload(d.mesh_positions)
            self.buf["mnormal"].upload(d.mesh_normals)
            self.buf["mcolor"].upload(d.mesh_colors)
            self.mesh_counts = (int(d.mesh_opaque), int(mesh.shape[0]) - int(d.mesh_opaque))
        else:
            self.mesh_counts = (0, 0)
        self._dirty = False

    def draw(self, camera, width: int, height: int, settings) -> None:
        from OpenGL import GL
        self.clear(settings, width, height)
        if self.data is None:
            return
        if self._dirty:
            self._upload()
        view, proj = self.matrices(camera, width, height)
        n_points, n_lines = self.counts
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glDisable(GL.GL_BLEND)
        gamma = float(settings.gamma)
        n_opaque, n_clear = self.mesh_counts
        if n_opaque:
            # rigid surfaces, pushed a little back so their outlines and touching particles
            # win the depth test
            GL.glEnable(GL.GL_POLYGON_OFFSET_FILL)
            GL.glPolygonOffset(1.0, 1.0)
            self._draw_mesh(view, proj, gamma, settings, 0, n_opaque)
            GL.glDisable(GL.GL_POLYGON_OFFSET_FILL)

        if n_points and (self.data.spheres or self.data.ring_radius > 0):
            GL.glUseProgram(self.sprite)
            try:
                GL.glEnable(GL_VERTEX_PROGRAM_POINT_SIZE)
                GL.glEnable(GL_POINT_SPRITE)
            except Exception:                               # noqa: BLE001 (core profile)
                pass
            GL.glUniformMatrix4fv(self.u["u_modelview"], 1, GL.GL_TRUE, view)
            GL.glUniformMatrix4fv(self.u["u_projection"], 1, GL.GL_TRUE, proj)
            GL.glUniform1f(self.u["u_viewport_height"], float(height))
            GL.glUniform1f(self.u["u_gamma"], gamma)
            self._bind(self.buf["pos"], 0, 3, GL.GL_FLOAT, False)
            self._bind(self.buf["radius"], 1, 1, GL.GL_FLOAT, False)
            self._bind(self.buf["color"], 2, 3, GL.GL_UNSIGNED_BYTE, True)
            if self.data.spheres:
                GL.glUniform1f(self.u["u_radius_override"], 0.0)
                GL.glUniform1i(self.u["u_mode"], 0 if settings.shading == "lit" else 1)
                GL.glDrawArrays(GL.GL_POINTS, 0, n_points)
            if self.data.ring_radius > 0:
                GL.glEnable(GL.GL_BLEND)
                GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
                GL.glDepthMask(GL.GL_FALSE)
                GL.glUniform1f(self.u["u_radius_override"], float(self.data.ring_radius))
                GL.glUniform1i(self.u["u_mode"], 2)
                GL.glDrawArrays(GL.GL_POINTS, 0, n_points)
                GL.glDepthMask(GL.GL_TRUE)
                GL.glDisable(GL.GL_BLEND)
            for loc in (0, 1, 2):
                GL.glDisableVertexAttribArray(loc)

        if n_lines:
            GL.glUseProgram(self.line)
            GL.glUniformMatrix4fv(self.ul["u_modelview"], 1, GL.GL_TRUE, view)
            GL.glUniformMatrix4fv(self.ul["u_projection"], 1, GL.GL_TRUE, proj)
            GL.glUniform1f(self.ul["u_gamma"], gamma)
            self._bind(self.buf["lpos"], 0, 3, GL.GL_FLOAT, False)
            self._bind(self.buf["lcolor"], 2, 3, GL.GL_UNSIGNED_BYTE, True)
            GL.glDrawArrays(GL.GL_LINES, 0, n_lines)
            GL.glDisableVertexAttribArray(0)
            GL.glDisableVertexAttribArray(2)
        if n_clear:                                 # symmetry planes: translucent, last
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glDepthMask(GL.GL_FALSE)
            # a plane is seen from the material's side only (its front face, see
            # chipsim.snapshot_geometry.plane_quad): never tinting the material in front
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glFrontFace(GL.GL_CCW)
            GL.glCullFace(GL.GL_BACK)
            self._draw_mesh(view, proj, gamma, settings, n_opaque, n_clear)
            GL.glDisable(GL.GL_CULL_FACE)
            GL.glDepthMask(GL.GL_TRUE)
            GL.glDisable(GL.GL_BLEND)
        GL.glUseProgram(0)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        try:
            GL.glDisable(GL_POINT_SPRITE)
            GL.glDisable(GL_VERTEX_PROGRAM_POINT_SIZE)
        except Exception:                                   # noqa: BLE001 (core profile)
            pass
        self.restore_state()

    def _draw_mesh(self, view, proj, gamma, settings, first: int, count: int) -> None:
        from OpenGL import GL
        GL.glUseProgram(self.mesh)
        GL.glUniformMatrix4fv(self.um["u_modelview"], 1, GL.GL_TRUE, view)
        GL.glUniformMatrix4fv(self.um["u_projection"], 1, GL.GL_TRUE, proj)
        GL.glUniform1f(self.um["u_gamma"], gamma)
        GL.glUniform1i(self.um["u_flat"], 1 if settings.shading == "flat" else 0)
        self._bind(self.buf["mpos"], 0, 3, GL.GL_FLOAT, False)
        self._bind(self.buf["mnormal"], 1, 3, GL.GL_FLOAT, False)
        self._bind(self.buf["mcolor"], 2, 4, GL.GL_UNSIGNED_BYTE, True)
        GL.glDrawArrays(GL.GL_TRIANGLES, int(first), int(count))
        for loc in (0, 1, 2):
            GL.glDisableVertexAttribArray(loc)

    @staticmethod
    def _bind(buf: _Buffer, loc: int, size: int, gltype, normalized: bool) -> None:
        from OpenGL import GL
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, buf.id)
        GL.glEnableVertexAttribArray(loc)
        GL.glVertexAttribPointer(loc, size, gltype, GL.GL_TRUE if normalized else GL.GL_FALSE,
                                 0, ctypes.c_void_p(0))

    def release(self) -> None:
        from OpenGL import GL
        for b in getattr(self, "buf", {}).values():
            b.delete()
        for prog in (getattr(self, "sprite", 0), getattr(self, "line", 0),
                     getattr(self, "mesh", 0)):
            if prog:
                GL.glDeleteProgram(prog)
        self.buf = {}
