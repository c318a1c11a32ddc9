"""Legacy renderer for OpenGL 1.4: fixed-function round points, no shaders (seed 6.1.1, 6.2.2).

What it uses is all in OpenGL 1.4: client-side vertex and colour arrays (1.1), the fixed
projection and modelview matrices, GL_POINT_SMOOTH for round points and point parameters (1.4)
for distance attenuation. With attenuation coefficients (0, 0, 1) the drawn size is

    size / sqrt(d^2) = size / d,    size = 2 r f (H / 2)

so a particle of radius r at eye distance d gets the diameter of ``chipsim.render.camera`` (the
same as the modern renderer's sprites, up to d versus -z_eye off the view axis). Fixed-function
points have one size per draw call, so particles are grouped by radius (usually one group per
material). No lighting: discs in the colour-map colour, with linear fog towards the background
as a depth cue when shading is "lit" (exact map colours with "flat"); gamma is applied to the
colours on the CPU. Smoothing-length rings are not drawn (they need a shader). Rigid surfaces
are triangles from client-side arrays lit by the fixed-function light 0 from the eye (ambient
0.35, the normals ``grad phi`` pointing out of the body), symmetry planes translucent and
unlit; both with polygon offset (1.1) behind their outlines.
"""

from __future__ import annotations

import numpy as np

from chipsim.render import colormap as cm
from chipsim.render.gl_renderer import Renderer, max_point_size

GL_POINT_SIZE_MIN = 0x8126
GL_POINT_SIZE_MAX = 0x8127
GL_POINT_DISTANCE_ATTENUATION = 0x8129


class LegacyRenderer(Renderer):
    """GL 1.4 fixed-function points with distance attenuation."""

    name = "legacy"
    supports_rings = False

    def initialize(self) -> None:
        from chipsim.render.gl_renderer import gl_info
        self.info = gl_info()
        self.max_point_size = max_point_size()
        self._arrays = None
        self._gamma = None

    def _prepare(self, gamma: float) -> None:
        d = self.data
        order = np.argsort(d.radius, kind="stable")
        radius = d.radius[order]
        pos = np.ascontiguousarray(d.positions[order], np.float32)
        colors = np.ascontiguousarray(cm.gamma_correct(d.colors[order], gamma), np.uint8)
        groups = []
        if radius.size:
            cuts = np.flatnonzero(np.diff(radius)) + 1
            starts = np.concatenate([[0], cuts])
            ends = np.concatenate([cuts, [radius.size]])
            groups = [(int(s), int(e - s), float(radius[s])) for s, e in zip(starts, ends)]
        lcolors = np.ascontiguousarray(cm.gamma_correct(d.line_colors, gamma), np.uint8)
        mesh = getattr(d, "mesh_positions", None)
        if mesh is not None and mesh.shape[0]:
            mcol = np.array(d.mesh_colors, np.uint8)
            mcol[:, :3] = cm.gamma_correct(mcol[:, :3], gamma)
            self._mesh = (np.ascontiguousarray(d.mesh_positions, np.float32),
                          np.ascontiguousarray(d.mesh_normals, np.float32),
                          np.ascontiguousarray(mcol, np.uint8), int(d.mesh_opaque))
        else:
            self._mesh = None
        self._arrays = (pos, colors, groups, np.ascontiguousarray(d.lines, np.float32), lcolors)
        self._gamma = gamma
        self._dirty = False

    def draw(self, camera, width: int, height: int, settings) -> None:
        from OpenGL import GL
        self.clear(settings, width, height)
        if self.data is None:
            return
        gamma = float(settings.gamma)
        if self._dirty or self._gamma != gamma:
            self._prepare(gamma)
        pos, colors, groups, lines, lcolors = self._arrays
        view, proj = self.matrices(camera, width, height)
        if bool(GL.glUseProgram):                 # a GL 2 context shared with the modern one
            GL.glUseProgram(0)
        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadMatrixf(np.ascontiguousarray(proj.T))
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixf(np.ascontiguousarray(view.T))
        GL.glDisable(GL.GL_LIGHTING)
        GL.glDisable(GL.GL_TEXTURE_2D)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glEnableClientState(GL.GL_COLOR_ARRAY)
        mesh = getattr(self, "_mesh", None)

        if settings.shading == "lit":
            # fog: f = (end - d) / (end - start), 1 in front of the scene, 0.5 at its back
            near = float(np.linalg.norm(camera.eye() - camera.target)) - camera.scene_radius
            GL.glEnable(GL.GL_FOG)
            GL.glFogi(GL.GL_FOG_MODE, GL.GL_LINEAR)
            GL.glFogf(GL.GL_FOG_START, max(near, 0.0))
            GL.glFogf(GL.GL_FOG_END, max(near, 0.0) + 4.0 * camera.scene_radius)
            GL.glFogfv(GL.GL_FOG_COLOR, np.array([*settings.background, 1.0], np.float32))
        if mesh is not None and mesh[3]:
            self._draw_mesh(mesh, 0, mesh[3], settings.shading == "lit", view)
        if self.data.spheres and pos.shape[0]:
            GL.glEnable(GL.GL_POINT_SMOOTH)
            GL.glHint(GL.GL_POINT_SMOOTH_HINT, GL.GL_NICEST)
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glEnable(GL.GL_ALPHA_TEST)
            GL.glAlphaFunc(GL.GL_GREATER, 0.5)     # no half-transparent rims in the depth buffer
            GL.glPointParameterfv(GL_POINT_DISTANCE_ATTENUATION,
                                  np.array([0.0, 0.0, 1.0], np.float32))
            GL.glPointParameterf(GL_POINT_SIZE_MIN, 1.0)
            GL.glPointParameterf(GL_POINT_SIZE_MAX, self.max_point_size)
            GL.glVertexPointer(3, GL.GL_FLOAT, 0, pos)
            GL.glColorPointer(3, GL.GL_UNSIGNED_BYTE, 0, colors)
            f = camera.focal()
            for first, count, radius in groups:
                # drawn size = S / sqrt(c d^2) with S = k size and c = k^2: the same size / d
                # for any k; k brings S to 1 px, so a micrometre particle (size << 1 at unit
                # distance) is not floored to 1 px before the attenuation divides by d
                size = 2.0 * radius * f * 0.5 * height
                k = 1.0 / size if size > 0 else 1.0
                GL.glPointParameterfv(GL_POINT_DISTANCE_ATTENUATION,
                                      np.array([0.0, 0.0, k * k], np.float32))
                GL.glPointSize(float(min(max(k * size, 1.0), 1e6)))
                GL.glDrawArrays(GL.GL_POINTS, first, count)
            GL.glDisable(GL.GL_ALPHA_TEST)
            GL.glDisable(GL.GL_BLEND)
            GL.glDisable(GL.GL_POINT_SMOOTH)

        if lines.shape[0]:
            GL.glVertexPointer(3, GL.GL_FLOAT, 0, lines)
            GL.glColorPointer(3, GL.GL_UNSIGNED_BYTE, 0, lcolors)
            GL.glDrawArrays(GL.GL_LINES, 0, int(lines.shape[0]))
        if mesh is not None and mesh[0].shape[0] > mesh[3]:
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glDepthMask(GL.GL_FALSE)
            GL.glEnable(GL.GL_CULL_FACE)             # planes seen from the material's side
            GL.glFrontFace(GL.GL_CCW)
            GL.glCullFace(GL.GL_BACK)
            self._draw_mesh(mesh, mesh[3], mesh[0].shape[0] - mesh[3], False, view)
            GL.glDisable(GL.GL_CULL_FACE)
            GL.glDepthMask(GL.GL_TRUE)
            GL.glDisable(GL.GL_BLEND)
        GL.glDisable(GL.GL_FOG)
        GL.glDisableClientState(GL.GL_COLOR_ARRAY)
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
        self.restore_state()

    @staticmethod
    def _draw_mesh(mesh, first: int, count: int, lit: bool, view) -> None:
        """Triangles ``first .. first + count`` of ``mesh`` (positions, normals, RGBA, opaque
        count) with fixed-function lighting from the eye when ``lit``."""
        from OpenGL import GL
        positions, normals, colors, _opaque = mesh
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, positions)
        GL.glColorPointer(4, GL.GL_UNSIGNED_BYTE, 0, colors)
        if lit:
            GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
            GL.glNormalPointer(GL.GL_FLOAT, 0, normals)
            GL.glPushMatrix()
            GL.glLoadIdentity()                      # light 0 fixed to the eye
            GL.glLightfv(GL.GL_LIGHT0, GL.GL_POSITION,
                         np.array([0.25, 0.35, 1.0, 0.0], np.float32))
            GL.glPopMatrix()
            GL.glLightfv(GL.GL_LIGHT0, GL.GL_DIFFUSE, np.array([0.65, 0.65, 0.65, 1.0],
                                                               np.float32))
            GL.glLightfv(GL.GL_LIGHT0, GL.GL_SPECULAR, np.zeros(4, np.float32))
            GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, np.array([0.35, 0.35, 0.35, 1.0],
                                                                  np.float32))
            GL.glColorMaterial(GL.GL_FRONT_AND_BACK, GL.GL_AMBIENT_AND_DIFFUSE)
            GL.glEnable(GL.GL_COLOR_MATERIAL)
            GL.glEnable(GL.GL_NORMALIZE)
            GL.glEnable(GL.GL_LIGHT0)
            GL.glEnable(GL.GL_LIGHTING)
        GL.glEnable(GL.GL_POLYGON_OFFSET_FILL)
        GL.glPolygonOffset(1.0, 1.0)
        GL.glDrawArrays(GL.GL_TRIANGLES, int(first), int(count))
        GL.glDisable(GL.GL_POLYGON_OFFSET_FILL)
        if lit:
            GL.glDisable(GL.GL_LIGHTING)
            GL.glDisable(GL.GL_LIGHT0)
            GL.glDisable(GL.GL_NORMALIZE)
            GL.glDisable(GL.GL_COLOR_MATERIAL)
            GL.glDisableClientState(GL.GL_NORMAL_ARRAY)

    def release(self) -> None:
        self._arrays = None
