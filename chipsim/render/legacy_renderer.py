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
colours on the CPU. Smoothing-length rings are not drawn (they need a shader).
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

        if settings.shading == "lit":
            # fog: f = (end - d) / (end - start), 1 in front of the scene, 0.5 at its back
            near = float(np.linalg.norm(camera.eye() - camera.target)) - camera.scene_radius
            GL.glEnable(GL.GL_FOG)
            GL.glFogi(GL.GL_FOG_MODE, GL.GL_LINEAR)
            GL.glFogf(GL.GL_FOG_START, max(near, 0.0))
            GL.glFogf(GL.GL_FOG_END, max(near, 0.0) + 4.0 * camera.scene_radius)
            GL.glFogfv(GL.GL_FOG_COLOR, np.array([*settings.background, 1.0], np.float32))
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
                size = 2.0 * radius * f * 0.5 * height
                GL.glPointSize(float(min(max(size, 1.0), 1e6)))
                GL.glDrawArrays(GL.GL_POINTS, first, count)
            GL.glDisable(GL.GL_ALPHA_TEST)
            GL.glDisable(GL.GL_BLEND)
            GL.glDisable(GL.GL_POINT_SMOOTH)

        if lines.shape[0]:
            GL.glVertexPointer(3, GL.GL_FLOAT, 0, lines)
            GL.glColorPointer(3, GL.GL_UNSIGNED_BYTE, 0, lcolors)
            GL.glDrawArrays(GL.GL_LINES, 0, int(lines.shape[0]))
        GL.glDisable(GL.GL_FOG)
        GL.glDisableClientState(GL.GL_COLOR_ARRAY)
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
        self.restore_state()

    def release(self) -> None:
        self._arrays = None
