"""The render widget: a QOpenGLWidget that shows snapshots with the modern or legacy renderer.

``set_snapshot`` stores the snapshot and marks the render data dirty; ``paintGL`` rebuilds the
arrays (clip slab, colours) when the snapshot or the settings changed, the renderer uploads
them, and the legend and info text are painted over the frame with a QPainter. Camera moves
only redraw. The renderer is chosen in ``initializeGL`` (auto: the GLSL one when the context has
GL 2.1 + GLSL 1.20, else the GL 1.4 one; seed 6.1.1) and can be switched at run time.

Mouse: left drag orbits (free camera: looks around; 2D scenes stay face-on and pan instead),
right or middle drag pans, the wheel zooms. Camera presets (``set_preset``: fit all, front,
side, top, along the clip axis: onto the clipping slab, cutting zone, follow tool: the
cutting zone moving with the tool) refit the view;
Home refits with the current one.
Keys: W/S or Up/Down forward/back, A/D or Left/Right sideways, Q/E down/up, Home resets the view.

Probe: with no button down, the particle under the pointer is looked up
(``chipsim.render.probe.pick``) and ``probed(index, rows)`` is emitted (-1 and no rows when
there is none); Ctrl + left click picks a point (the particle's centre), and two picks emit
``distance_measured(text)``.
"""

from __future__ import annotations

import time

from PySide6.QtCore import QPoint, Qt, Signal
from PySide6.QtGui import QPainter, QSurfaceFormat
from PySide6.QtOpenGLWidgets import QOpenGLWidget

from chipsim.errors import ChipSimError
from chipsim.render.colormap import RangeTracker
from chipsim.render.scene import (
    ALONG_CLIP_AXIS,
    RenderSettings,
    available_presets,
    build_render_data,
    initial_preset,
    preset_camera,
    preset_for_clip_axis,
)


def surface_format() -> QSurfaceFormat:
    """OpenGL 2.1 compatibility profile with a 24-bit depth buffer (the legacy renderer
    needs the fixed-function pipeline, so no core profile)."""
    fmt = QSurfaceFormat()
    fmt.setRenderableType(QSurfaceFormat.RenderableType.OpenGL)
    fmt.setVersion(2, 1)
    fmt.setProfile(QSurfaceFormat.OpenGLContextProfile.CompatibilityProfile)
    fmt.setDepthBufferSize(24)
    fmt.setSwapInterval(0)
    return fmt


class GLView(QOpenGLWidget):
    """Particle view. Signals: ``renderer_changed(name, note)``, ``frame_drawn(ms)``,
    ``render_failed(message)``."""

    renderer_changed = Signal(str, str)
    frame_drawn = Signal(float)
    render_failed = Signal(str)
    #: (snapshot index or -1, [(name, value text)]) of the particle under the pointer
    probed = Signal(int, object)
    #: the distance between the last two Ctrl + click picks
    distance_measured = Signal(str)

    def __init__(self, renderer: str = "auto", parent=None):
        super().__init__(parent)
        self.setFormat(surface_format())
        self.setFocusPolicy(Qt.FocusPolicy.StrongFocus)
        self.setMinimumSize(320, 240)
        self.requested = renderer
        self.renderer = None
        self.gl = {}
        self.note = ""
        self.settings = RenderSettings()
        self.ranges = RangeTracker()
        self.snapshot = None
        self.data = None
        self.camera = None
        #: camera preset (chipsim.render.scene.PRESETS) used when the view is fitted; None:
        #: the scene's own (the cutting zone in cutting scenes, else "fit all")
        self.preset = None
        self._rebuild = False
        self._mouse = None
        self._button = None
        self._paint_times: list[float] = []
        self.last_frame_ms = 0.0
        #: glFinish at the end of every paint, so ``last_frame_ms`` is the finished frame
        self.finish_each_frame = False
        #: legend and info text pre-painted into images that are repainted only when they
        #: change
        from chipsim.render.overlay import OverlayCache
        self._overlay = OverlayCache()
        self.setMouseTracking(True)
        self._probe_at = None
        self.probe_index = -1
        self.picks: list = []
        from PySide6.QtCore import QTimer
        self._probe_timer = QTimer(self)
        self._probe_timer.setSingleShot(True)
        self._probe_timer.setInterval(30)          # at most ~30 look-ups a second
        self._probe_timer.timeout.connect(self._probe)

    # --- data ---------------------------------------------------------------------------------

    def set_snapshot(self, snapshot, refit: bool = False) -> None:
        old = self.snapshot
        self.snapshot = snapshot
        if (not refit and self.camera is not None and old is not None
                and self.current_preset() == "follow tool"):
            # the view moves with the tool (its surface's offset, or its particles' mean)
            from chipsim.render.scene import tool_position
            a, b = tool_position(old), tool_position(snapshot)
            if a is not None and b is not None:
                self.camera.target = self.camera.target + (b - a)
                self.camera.position = self.camera.position + (b - a)
        if refit or self.camera is None:
            self.camera = preset_camera(snapshot, self.current_preset(), self._aspect())
        self._rebuild = True
        self.update()

    def current_preset(self) -> str:
        """The camera preset the view is fitted with for the current snapshot."""
        if self.snapshot is None:
            return self.preset or "fit all"
        if self.preset in available_presets(self.snapshot):
            if self.preset == ALONG_CLIP_AXIS:       # onto the clip slab: side, top or front
                return preset_for_clip_axis(self.settings.clip_axis)
            return self.preset
        return initial_preset(self.snapshot)

    def set_preset(self, name: str | None) -> None:
        """Fit the camera with preset ``name`` (None: the scene's own) now."""
        self.preset = name
        self.reset_view()

    def update_settings(self, **changes) -> None:
        """Change view settings (RenderSettings fields) and redraw."""
        for k, v in changes.items():
            if not hasattr(self.settings, k):
                raise AttributeError(f"unknown render setting {k!r}")
            setattr(self.settings, k, v)
        self._rebuild = True
        if "clip_axis" in changes and self.preset == ALONG_CLIP_AXIS:
            self.reset_view()                       # keep looking along the new axis
        self.update()

    def reset_ranges(self) -> None:
        self.ranges.reset()
        self._rebuild = True
        self.update()

    def reset_view(self) -> None:
        if self.snapshot is not None:
            free = self.camera.free if self.camera else False
            self.camera = preset_camera(self.snapshot, self.current_preset(), self._aspect())
            self.camera.set_free(free)
            self.update()

    def _aspect(self) -> float:
        return max(self.width(), 1) / max(self.height(), 1)

    # --- renderer -----------------------------------------------------------------------------

    @property
    def renderer_name(self) -> str:
        return self.renderer.name if self.renderer else ""

    def set_renderer(self, kind: str) -> None:
        """Switch to "modern", "legacy" or "auto" (applied now if the context exists)."""
        self.requested = kind
        if self.renderer is None:
            return
        self.makeCurrent()
        try:
            self._create_renderer()
        finally:
            self.doneCurrent()
        self._rebuild = True
        self.update()

    def _create_renderer(self) -> None:
        from chipsim.render.gl_renderer import RendererError, initialize_renderer
        if self.renderer is not None:
            self.renderer.release()
            self.renderer = None
        try:
            self.renderer, self.gl, self.note = initialize_renderer(self.requested)
        except RendererError as err:
            self.renderer, self.gl, _ = initialize_renderer("legacy")
            self.note = str(err)
            self.render_failed.emit(str(err))
        self.renderer_changed.emit(self.renderer.name, self.note)

    def initializeGL(self) -> None:
        self._create_renderer()

    # --- painting -----------------------------------------------------------------------------

    def paintGL(self) -> None:
        t0 = time.perf_counter()
        dpr = self.devicePixelRatioF()
        w, h = int(self.width() * dpr), int(self.height() * dpr)
        if self.snapshot is not None and self._rebuild:
            self._rebuild = False
            try:
                self.data = build_render_data(self.snapshot, self.settings, self.ranges)
            except ChipSimError as err:
                # an attribute the new snapshot lacks (after a reload): fall back to material
                self.settings.attribute = "material"
                self.data = build_render_data(self.snapshot, self.settings, self.ranges)
                self.render_failed.emit(str(err))
            self.renderer.set_data(self.data)
        painter = QPainter(self)
        painter.beginNativePainting()
        try:
            if self.camera is None:
                from chipsim.render.camera import Camera
                self.camera = Camera()
            self.renderer.draw(self.camera, w, h, self.settings)
        finally:
            painter.endNativePainting()
        if self.data is not None and self.snapshot is not None:
            from chipsim.render.overlay import info_lines
            # legend and info text as two pre-painted images (OverlayCache), not a few
            # hundred QPainter calls on the GL paint engine every frame
            legend = self.data.legend if self.settings.show_legend else None
            for corner, image in self._overlay.images(self.width(), self.height(), legend,
                                                      info_lines(self.snapshot, self.data),
                                                      self.settings.gamma, dpr):
                painter.drawImage(corner, image)
        painter.end()
        if self.finish_each_frame:                 # benchmarks: time the real work
            from OpenGL import GL
            GL.glFinish()
        now = time.perf_counter()
        self.last_frame_ms = 1e3 * (now - t0)
        self._paint_times.append(now)
        self._paint_times = [t for t in self._paint_times if now - t <= 2.0]
        self.frame_drawn.emit(self.last_frame_ms)

    def fps(self) -> float:
        """Frames drawn per second over the last two seconds."""
        now = time.perf_counter()
        recent = [t for t in self._paint_times if now - t <= 2.0]
        if len(recent) < 2:
            return 0.0
        span = max(now - recent[0], 1e-9)
        return (len(recent) - 1) / span if span > 0.2 else 0.0

    def grab_image(self):
        """The current frame (with legend) as a QImage, rendered now."""
        return self.grabFramebuffer()

    # --- mouse and keyboard -------------------------------------------------------------------

    def pick_at(self, x: float, y: float) -> int:
        """Snapshot index of the particle drawn at widget point (x, y), or -1."""
        if self.data is None or self.camera is None or self.snapshot is None:
            return -1
        from chipsim.render.probe import pick
        k = pick(self.data, self.camera, max(self.width(), 1), max(self.height(), 1), x, y)
        return -1 if k is None else k

    def _probe(self) -> None:
        if self._probe_at is None or self.snapshot is None:
            return
        from chipsim.render.probe import probe_rows
        k = self.pick_at(*self._probe_at)
        self.probe_index = k
        self.probed.emit(k, probe_rows(self.snapshot, k) if k >= 0 else [])

    def leaveEvent(self, event) -> None:
        self._probe_at = None
        if self.probe_index >= 0:
            self.probe_index = -1
            self.probed.emit(-1, [])
        super().leaveEvent(event)

    def mousePressEvent(self, event) -> None:
        self._mouse = event.position().toPoint()
        self._button = event.button()
        self.setFocus()
        if (event.button() == Qt.MouseButton.LeftButton
                and event.modifiers() & Qt.KeyboardModifier.ControlModifier):
            self._mouse = None                     # a pick, not a drag
            k = self.pick_at(event.position().x(), event.position().y())
            if k >= 0:
                from chipsim.render.probe import distance_text
                self.picks = (self.picks + [self.snapshot.positions3()[k]])[-2:]
                if len(self.picks) == 2:
                    self.distance_measured.emit(distance_text(*self.picks))

    def mouseReleaseEvent(self, event) -> None:
        self._mouse = None
        self._button = None

    def mouseMoveEvent(self, event) -> None:
        if self._mouse is None:
            self._probe_at = (event.position().x(), event.position().y())
            self._probe_timer.start()
            return
        if self.camera is None:
            return
        pos = event.position().toPoint()
        d: QPoint = pos - self._mouse
        self._mouse = pos
        flat = self.snapshot is not None and self.snapshot.dim == 2
        if self._button == Qt.MouseButton.LeftButton and not flat:
            self.camera.rotate(d.x(), d.y())      # 2D scenes stay face-on: left drag pans
        else:
            self.camera.pan(d.x(), d.y(), self.height())
        self.update()

    def wheelEvent(self, event) -> None:
        if self.camera is None:
            return
        self.camera.zoom(event.angleDelta().y() / 120.0)
        self.update()

    KEYS = {
        Qt.Key.Key_W: (1, 0, 0), Qt.Key.Key_Up: (1, 0, 0),
        Qt.Key.Key_S: (-1, 0, 0), Qt.Key.Key_Down: (-1, 0, 0),
        Qt.Key.Key_D: (0, 1, 0), Qt.Key.Key_Right: (0, 1, 0),
        Qt.Key.Key_A: (0, -1, 0), Qt.Key.Key_Left: (0, -1, 0),
        Qt.Key.Key_E: (0, 0, 1), Qt.Key.Key_Q: (0, 0, -1),
    }

    def keyPressEvent(self, event) -> None:
        key = event.key()
        if key == Qt.Key.Key_Home:
            self.reset_view()
            return
        move = self.KEYS.get(key)
        if move is None or self.camera is None:
            super().keyPressEvent(event)
            return
        self.camera.move(*move)
        self.update()
