"""The ChipSim main window (seed 5.2 and user guide 3): open a project, start/stop/step/reset,
watch the particles, colour them by a physical quantity, export pictures and state.

Layout as in the seed: the visualisation controls at the top left, export below them, the
simulation controls at the bottom left; the render view in the centre with the plotter above it
(hidden until "show plotter" is checked); simulated time, step, particle count, compute time
per step and frames per second always visible in the status bar.

The window only knows the Simulation API through its worker thread and Snapshots
(DESIGN.md): commands go to :class:`~chipsim.gui.worker.SimulationWorker` as queued signals,
snapshots come back by signal. Errors (a broken project file, a blown-up run) are shown in a
dialog with the reader's message; the window stays usable.

Replay (File > Open output folder, ``chipsim gui OUTDIR``): the state files and frames of a
run's folder on a time slider under the view (``chipsim.gui.replay``), played forwards or
backwards; a step with a state file is drawn as particles with every view option, a step with
only a frame shows the picture; "Resume here" loads the state shown and runs on from it.

``run_gui`` is the entry point of ``chipsim gui``; with ``steps``/``screenshot`` it runs N steps,
saves a screenshot and exits (scriptable, used by the tests and the README pictures).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from PySide6.QtCore import QPoint, QRect, QSettings, Qt, QTimer, Signal, Slot
from PySide6.QtGui import QAction, QImage, QKeySequence, QPainter
from PySide6.QtWidgets import (
    QApplication,
    QComboBox,
    QDockWidget,
    QDoubleSpinBox,
    QFileDialog,
    QFormLayout,
    QFrame,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QListWidget,
    QListWidgetItem,
    QMainWindow,
    QMessageBox,
    QProgressBar,
    QScrollArea,
    QSlider,
    QSpinBox,
    QSplitter,
    QStackedWidget,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from chipsim.gui.gl_widget import GLView
from chipsim.gui.parameter_panel import ParameterPanel
from chipsim.gui.plotter import Plotter
from chipsim.gui.widgets import button, check_box
from chipsim.gui.worker import WorkerThread
from chipsim.render import colormap as cm

MAX_RECENT = 8
#: after a snapshot is on the screen, wait this many times what showing it cost (from its
#: arrival to the composed window: the render data, the paint, the plotter and the labels,
#: the window's composition and buffer swap) before taking the next one: while a run steps
#: the GUI thread spends at most a quarter of its time on frames, so it answers input within
#: a frame's time (benchmarks/gui_event_gaps.py)
PAINT_REST = 3.0
#: take the next snapshot after this long even if nothing was drawn (hidden view) [ms]
FALLBACK_RELEASE_MS = 1000
AXES = ("x", "y", "z")
#: replay: one step of the timeline every this many ms while playing
REPLAY_INTERVAL_MS = 120


class MainWindow(QMainWindow):
    """Main window. Signals for tests and scripts (all emitted in the GUI thread):
    ``project_loaded(info)``, ``snapshot_shown(snapshot)``, ``error_shown(title, message)``,
    ``state_saved(path)``, ``steps_finished(step)``."""

    # commands to the worker (queued: the worker lives in its own thread)
    _cmd_load = Signal(object)
    _cmd_load_state = Signal(str)
    _cmd_reset = Signal()
    _cmd_start = Signal()
    _cmd_step = Signal()
    _cmd_run_steps = Signal(int)
    _cmd_save = Signal(str)
    _cmd_frame_every = Signal(int)
    _cmd_replay_open = Signal(str)
    _cmd_replay_show = Signal(int)
    _cmd_apply = Signal(object, str)

    project_loaded = Signal(object)
    snapshot_shown = Signal(object)
    error_shown = Signal(str, str)
    state_saved = Signal(str)
    steps_finished = Signal(int)
    #: (info) after an output folder was opened for replay; (position) after a replay step
    #: was shown (its state in the view, or its frame)
    replay_opened = Signal(object)
    replay_shown = Signal(int)
    #: (message) a typed colour range was refused (the view keeps its range)
    range_refused = Signal(str)

    def __init__(self, renderer: str = "auto", settings: QSettings | None = None,
                 batch_seconds: float = 0.05, interactive_errors: bool = True):
        super().__init__()
        self.setWindowTitle("ChipSim")
        self.qsettings = settings if settings is not None else QSettings("ChipSim", "chipsim")
        self.interactive_errors = interactive_errors
        self.snapshot = None
        self.info = None
        self.project_path = None        # the last project file that loaded
        self.out_folder = None          # its export folder (or a state file's folder)
        self.error_dialog = None
        self.errors: list[tuple[str, str]] = []
        self.frames = None
        self.frame_folder = None
        self._last_stats = {}
        self._running = False

        self.view = GLView(renderer)
        self.plotter = Plotter()
        self.plotter.hide()
        # the view, or a replayed frame (a picture of a step without a state file)
        self.frame_label = QLabel()
        self.frame_label.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.frame_label.setStyleSheet("background: #1c1f24; color: #ccc")
        self.frame_label.setMinimumSize(320, 240)
        self.view_stack = QStackedWidget()
        self.view_stack.addWidget(self.view)
        self.view_stack.addWidget(self.frame_label)
        split = QSplitter(Qt.Orientation.Vertical)
        split.addWidget(self.plotter)
        split.addWidget(self.view_stack)
        split.setStretchFactor(0, 1)
        split.setStretchFactor(1, 3)
        self.setCentralWidget(split)

        self.replay_index = None
        self._replay_info = None
        self.replay_position = -1
        self._replay_wanted = None
        self._replay_pending = False
        self._replay_direction = 0
        self._replay_timer = QTimer(self)
        self._replay_timer.setInterval(REPLAY_INTERVAL_MS)
        self._replay_timer.timeout.connect(self._replay_tick)
        self._build_actions()
        self._build_controls()
        self._build_parameters()
        self._build_replay_bar()
        self._build_status()

        self.worker_thread = WorkerThread(batch_seconds)
        w = self.worker = self.worker_thread.worker
        self._cmd_load.connect(w.load_project)
        self._cmd_load_state.connect(w.load_state)
        self._cmd_reset.connect(w.reset)
        self._cmd_start.connect(w.start)
        self._cmd_step.connect(w.step_once)
        self._cmd_run_steps.connect(w.run_steps)
        self._cmd_save.connect(w.save_state)
        self._cmd_frame_every.connect(w.set_frame_every)
        self._cmd_replay_open.connect(w.open_replay)
        self._cmd_replay_show.connect(w.replay_show)
        self._cmd_apply.connect(w.apply_project)
        w.replay_opened.connect(self._on_replay_opened)
        w.replay_frame.connect(self._on_replay_frame)
        w.loaded.connect(self._on_loaded)
        w.snapshot_ready.connect(self._on_snapshot)
        w.failed.connect(self.show_error)
        w.running_changed.connect(self._on_running)
        w.steps_done.connect(self._on_steps_done)
        w.finished.connect(self._on_finished)
        w.saved.connect(self._on_saved)
        self.view.renderer_changed.connect(self._on_renderer)
        self.view.frameSwapped.connect(self._on_frame_swapped)
        self._awaiting_paint = False
        self._snapshot_at = 0.0
        # one timer hands the next snapshot over: after the rest, or after the fallback when
        # nothing was drawn (a hidden view); restarting it drops the earlier deadline (one
        # shot per snapshot would let a stale fallback cut a later rest short)
        self._release_timer = QTimer(self)
        self._release_timer.setSingleShot(True)
        self._release_timer.timeout.connect(self.worker.snapshot_consumed)
        #: rest after a frame, in frames (PAINT_REST)
        self.paint_rest = PAINT_REST
        #: what showing the last snapshot cost [ms] (arrival to the swapped frame)
        self.last_frame_cost_ms = 0.0
        self.view.render_failed.connect(lambda msg: self.show_error("Renderer", msg))
        self.view.probed.connect(self._on_probed)
        self.view.distance_measured.connect(
            lambda text: self.statusBar().showMessage(text, 15000))
        #: the rows of the last probe (the particle under the pointer), [] for none
        self.probe_rows: list = []
        self._fps_timer = QTimer(self)
        self._fps_timer.timeout.connect(lambda: self._running or self._update_fps())
        self._fps_timer.start(500)
        self._update_enabled()
        self.resize(1280, 860)

    # --- construction -------------------------------------------------------------------------

    def _action(self, text, slot, shortcut=None, tip=None) -> QAction:
        a = QAction(text, self)
        if shortcut:
            a.setShortcut(QKeySequence(shortcut))
        if tip:
            a.setToolTip(tip)
        a.triggered.connect(slot)
        return a

    def _build_actions(self) -> None:
        self.act_open = self._action("&Open project...", self.open_project_dialog, "Ctrl+O")
        self.act_replay = self._action("Open output &folder (replay)...",
                                       self.open_replay_dialog, "Ctrl+Shift+O")
        self.act_reset = self._action("&Reset (reload project)", self.reset, "Ctrl+R")
        self.act_save = self._action("&Save state...", self.save_state_dialog, "Ctrl+S")
        self.act_load = self._action("&Load state...", self.load_state_dialog, "Ctrl+L")
        self.act_shot = self._action("Screens&hot...", self.screenshot_dialog, "F12")
        self.act_plot_csv = self._action("Export plot &data (CSV)...", self.plot_csv_dialog)
        self.act_quit = self._action("&Quit", self.close, "Ctrl+Q")
        self.act_start = self._action("Start", self.toggle_running, "F5")
        self.act_step = self._action("Step", self.step_once, "F6")
        menu = self.menuBar().addMenu("&File")
        menu.addAction(self.act_open)
        menu.addAction(self.act_replay)
        self.recent_menu = menu.addMenu("Open &recent")
        menu.addAction(self.act_reset)
        menu.addSeparator()
        menu.addAction(self.act_save)
        menu.addAction(self.act_load)
        menu.addSeparator()
        menu.addAction(self.act_shot)
        menu.addAction(self.act_plot_csv)
        menu.addSeparator()
        menu.addAction(self.act_quit)
        sim_menu = self.sim_menu = self.menuBar().addMenu("&Simulation")
        sim_menu.addAction(self.act_start)
        sim_menu.addAction(self.act_step)
        bar = self.main_toolbar = self.addToolBar("main")
        bar.setObjectName("main-toolbar")
        for a in (self.act_open, self.act_start, self.act_step, self.act_reset, self.act_save,
                  self.act_load, self.act_shot):
            bar.addAction(a)
        self._refresh_recent()

    def _build_controls(self) -> None:
        panel = QWidget()
        col = QVBoxLayout(panel)

        # visualisation (user guide 3.2)
        vis = QGroupBox("Visualization")
        form = QFormLayout(vis)
        self.attribute_box = QComboBox()
        self.attribute_box.addItem("material", "material")
        self.attribute_box.setSizeAdjustPolicy(
            QComboBox.SizeAdjustPolicy.AdjustToMinimumContentsLengthWithIcon)
        self.attribute_box.setMinimumContentsLength(14)
        self.attribute_box.currentIndexChanged.connect(
            lambda _i: self._on_attribute(self.attribute_box.currentData()))
        form.addRow("Attribute", self.attribute_box)
        self.colormap_box = QComboBox()
        self.colormap_box.addItems(list(cm.COLORMAPS) + [cm.COMPONENTS])
        self.colormap_box.currentTextChanged.connect(
            lambda name: self.view.update_settings(colormap=name))
        form.addRow("Colour map", self.colormap_box)
        self.global_range = check_box("global min/max", self._on_range_mode)
        form.addRow("", self.global_range)
        # a fixed colour range the user types, per attribute, in the attribute's unit; an
        # empty field keeps that end automatic (local or global)
        self.fixed_ranges: dict[str, tuple[float | None, float | None]] = {}
        range_row = QHBoxLayout()
        self.range_min = QLineEdit()
        self.range_max = QLineEdit()
        for edit, end in ((self.range_min, "min"), (self.range_max, "max")):
            edit.setPlaceholderText(f"{end}: auto")
            edit.setToolTip(f"the colour map's {end} in the attribute's unit (Return fixes "
                            "it; empty: automatic, local or global); values beyond it take "
                            "the colour of the end")
            edit.setMinimumWidth(60)
            edit.returnPressed.connect(self.apply_fixed_range)
        self.range_unit = QLabel("")
        range_row.addWidget(self.range_min, 1)
        range_row.addWidget(QLabel("to"))
        range_row.addWidget(self.range_max, 1)
        range_row.addWidget(self.range_unit)
        form.addRow("Fixed range", range_row)
        range_buttons = QHBoxLayout()
        self.range_fix = button("Fix range", self.apply_fixed_range,
                                "colour over the typed min and max (Return in a field)")
        self.range_auto = button("Auto", lambda: self.set_fixed_range("", ""),
                                 "empty both fields: the automatic range again")
        range_buttons.addWidget(self.range_fix)
        range_buttons.addWidget(self.range_auto)
        form.addRow("", range_buttons)
        self.range_message = QLabel("")
        self.range_message.setWordWrap(True)
        self.range_message.setStyleSheet("color: #d9534f")
        self.range_message.hide()
        form.addRow("", self.range_message)
        self.vector_field = check_box(
            "vector field", lambda on: self.view.update_settings(vector_field=on))
        form.addRow("", self.vector_field)
        self.flat = check_box(
            "flat shading (exact colours)",
            lambda on: self.view.update_settings(shading="flat" if on else "lit"))
        form.addRow("", self.flat)
        self.view_box = QComboBox()
        self.view_box.addItem("fit all")
        self.view_box.setToolTip("camera preset; Home refits the view with it")
        self.view_box.activated.connect(lambda _i: self.set_view(self.view_box.currentText()))
        form.addRow("View", self.view_box)
        self.free_camera = check_box("free camera", self._on_free_camera)
        form.addRow("", self.free_camera)
        self.show_plotter = check_box("show plotter", self.plotter.setVisible)
        form.addRow("", self.show_plotter)
        self.plot_quantity = QComboBox()
        self.plot_quantity.setToolTip("the plotter's third chart: max speed, or the maximum "
                                      "or mean over the free particles of a field; a new "
                                      "choice starts that chart from the next step on")
        self.plot_quantity.currentIndexChanged.connect(self._on_plot_quantity)
        form.addRow("Plotter chart", self.plot_quantity)
        self.cull = check_box("hide buried particles (faster)",
                              lambda on: self.view.update_settings(cull_hidden=on), True,
                              "skip particles inside a solid in scenes of 20,000 particles "
                              "or more; they are drawn again in a clipping slab")
        form.addRow("", self.cull)
        self.surfaces_box = check_box("rigid surfaces and symmetry planes",
                                      lambda on: self.view.update_settings(rigid_surfaces=on),
                                      True, "draw the tool, anvil and floor modelled as "
                                      "implicit surfaces as shaded geometry (off: their "
                                      "particles)")
        form.addRow("", self.surfaces_box)
        # hide or show bodies and materials (their particles and rigid surfaces)
        self.shown_list = QListWidget()
        self.shown_list.setToolTip("untick a body or a material to hide it in the view")
        self.shown_list.setFixedHeight(60)
        self.shown_list.itemChanged.connect(lambda _item: self._on_shown())
        form.addRow("Show", self.shown_list)
        self.rings = check_box("smoothing-length spheres",
                               lambda on: self.view.update_settings(smoothing_spheres=on))
        form.addRow("", self.rings)
        self.grid = check_box("neighbour-grid cells",
                              lambda on: self.view.update_settings(grid_cells=on))
        form.addRow("", self.grid)
        clip_row = QHBoxLayout()
        self.clip = check_box("one layer", self._on_clip)
        self.clip_axis = QComboBox()
        self.clip_axis.addItems(AXES)
        self.clip_axis.setCurrentIndex(2)
        self.clip_axis.currentIndexChanged.connect(self._on_clip)
        clip_row.addWidget(self.clip)
        clip_row.addWidget(self.clip_axis)
        form.addRow("Clip slab", clip_row)
        self.clip_pos = QSlider(Qt.Orientation.Horizontal)
        self.clip_pos.setRange(0, 1000)
        self.clip_pos.setValue(500)
        self.clip_pos.valueChanged.connect(self._on_clip)
        form.addRow("slab position", self.clip_pos)
        self.clip_layers = QDoubleSpinBox()
        self.clip_layers.setRange(0.5, 1000.0)
        self.clip_layers.setValue(1.0)
        self.clip_layers.setSuffix(" diameters")
        self.clip_layers.valueChanged.connect(self._on_clip)
        form.addRow("slab thickness", self.clip_layers)
        self.luma = QSlider(Qt.Orientation.Horizontal)
        self.luma.setRange(30, 300)            # gamma x 100
        self.luma.setValue(100)
        self.luma.valueChanged.connect(lambda v: self.view.update_settings(gamma=v / 100.0))
        form.addRow("Luma correction", self.luma)
        self.renderer_box = QComboBox()
        self.renderer_box.addItems(["modern", "legacy"])
        self.renderer_box.activated.connect(
            lambda _i: self.set_renderer(self.renderer_box.currentText()))
        form.addRow("Renderer", self.renderer_box)
        col.addWidget(vis)

        # export (user guide 3.3)
        exp = QGroupBox("Export")
        eform = QFormLayout(exp)
        frow = QHBoxLayout()
        self.frames_box = check_box("Frames every", self._on_frames)
        self.frames_every = QSpinBox()
        self.frames_every.setRange(1, 10_000_000)
        self.frames_every.setValue(100)
        self.frames_every.setSuffix(" steps")
        self.frames_every.valueChanged.connect(self._on_frames)
        frow.addWidget(self.frames_box)
        frow.addWidget(self.frames_every)
        eform.addRow(frow)
        self.shot_button = button("Screenshot", self.screenshot_dialog)
        eform.addRow(self.shot_button)
        col.addWidget(exp)

        # simulation (user guide 3.1)
        sim = QGroupBox("Simulation")
        srow = QHBoxLayout(sim)
        self.start_button = button("Start", self.toggle_running)
        self.step_button = button("Step", self.step_once)
        self.reset_button = button("Reset", self.reset)
        for b in (self.start_button, self.step_button, self.reset_button):
            srow.addWidget(b)
        col.addStretch(1)

        # visualisation and export scroll in a small window; the simulation controls stay
        # in sight below them
        self.controls_scroll = QScrollArea()
        self.controls_scroll.setWidgetResizable(True)
        self.controls_scroll.setFrameShape(QFrame.Shape.NoFrame)
        self.controls_scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.controls_scroll.setWidget(panel)
        panel.setMinimumWidth(panel.sizeHint().width())
        self.controls_scroll.setMinimumWidth(
            panel.sizeHint().width() + self.controls_scroll.verticalScrollBar().sizeHint().width())
        outer = QWidget()
        ocol = QVBoxLayout(outer)
        ocol.setContentsMargins(0, 0, 0, 0)
        ocol.addWidget(self.controls_scroll, 1)
        ocol.addWidget(sim)

        dock = QDockWidget("Controls", self)
        dock.setObjectName("controls")
        dock.setFeatures(QDockWidget.DockWidgetFeature.DockWidgetMovable)
        dock.setWidget(outer)
        self.addDockWidget(Qt.DockWidgetArea.LeftDockWidgetArea, dock)

    def _build_parameters(self) -> None:
        """The parameter panel (``chipsim.gui.parameter_panel``) in a dock on the right,
        hidden until Simulation > Parameters (Ctrl+P) shows it."""
        self.parameters = ParameterPanel()
        self.parameters.apply_requested.connect(self.apply_parameters)
        self.parameters.saved.connect(
            lambda path: self.statusBar().showMessage(f"project saved as {path}", 8000))
        self._apply_pending = None
        dock = self.parameters_dock = QDockWidget("Parameters", self)
        dock.setObjectName("parameters")
        dock.setWidget(self.parameters)
        self.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, dock)
        act = dock.toggleViewAction()
        act.setText("&Parameters")
        act.setShortcut(QKeySequence("Ctrl+P"))
        act.setToolTip("the project's keys: edit, Apply (rebuild the scene), Save as")
        self.act_parameters = act
        self.sim_menu.addSeparator()
        self.sim_menu.addAction(act)
        self.main_toolbar.addAction(act)
        dock.hide()

    def show_parameters(self, on: bool = True) -> None:
        self.parameters_dock.setVisible(on)

    def apply_parameters(self, data: dict) -> None:
        """Rebuild the scene from the parameter panel's edited project (as Reset does)."""
        self.stop()
        self._close_frames()
        self._apply_pending = data
        self.statusBar().showMessage("rebuilding the scene with the edited parameters")
        self._cmd_apply.emit(data, self.parameters.path or "")

    def _build_replay_bar(self) -> None:
        """Replay controls under the view: first, play backwards, step back, pause, step on,
        play forwards, last, the time slider, the time of the step shown, and Resume."""
        bar = self.replay_bar = self.addToolBar("replay")
        bar.setObjectName("replay-toolbar")
        bar.setMovable(False)
        bar.toggleViewAction().setVisible(False)     # shown by a replay only
        self.addToolBar(Qt.ToolBarArea.BottomToolBarArea, bar)

        def button(text, tip, slot):
            b = QToolButton()
            b.setText(text)
            b.setToolTip(tip)
            b.clicked.connect(slot)
            bar.addWidget(b)
            return b

        self.replay_first = button("|<", "first step", lambda: self.replay_seek(0))
        self.replay_back = button("<<", "play backwards", lambda: self.replay_play(-1))
        self.replay_prev = button("<", "one step back", lambda: self.replay_step(-1))
        self.replay_pause = button("||", "pause", self.replay_stop)
        self.replay_next = button(">", "one step on", lambda: self.replay_step(1))
        self.replay_fwd = button(">>", "play forwards", lambda: self.replay_play(1))
        self.replay_last = button(">|", "last step",
                                  lambda: self.replay_seek(len(self.replay_index) - 1))
        self.replay_slider = QSlider(Qt.Orientation.Horizontal)
        self.replay_slider.setMinimumWidth(200)
        self.replay_slider.setRange(0, 0)
        self.replay_slider.setToolTip("time: the state files and frames of the folder")
        self.replay_slider.valueChanged.connect(self.replay_seek)
        bar.addWidget(self.replay_slider)
        self.replay_label = QLabel("")
        self.replay_label.setMinimumWidth(260)
        bar.addWidget(self.replay_label)
        self.replay_resume = button("Resume here", "load this state file and run on from it",
                                    self.replay_resume_here)
        bar.hide()

    def _build_status(self) -> None:
        bar = self.statusBar()
        self.time_label = QLabel("t = 0 s")
        self.step_label = QLabel("step 0")
        self.count_label = QLabel("0 particles")
        self.compute_label = QLabel("- ms/step")
        self.fps_label = QLabel("0 fps")
        self.renderer_label = QLabel("")
        # progress towards maxSimulationTime and the time left at the recent speed
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setFormat("%p %")
        self.progress.setFixedSize(140, self.progress.sizeHint().height())   # as the labels
        self.progress.setToolTip("simulated time / maxSimulationTime")
        self.progress.hide()
        self.eta_label = QLabel("")
        self.probe_label = QLabel("")
        self.probe_label.setToolTip("the particle under the mouse pointer")
        # the labels a run rewrites with every snapshot have a fixed size: a label whose size
        # may change asks the status bar, and it the main window, for a new layout, which
        # repaints the dock separator in a second composition of the whole window after every
        # frame (a third of the GUI thread's time under a software rasteriser)
        for lab, longest in ((self.time_label, "t = 8.88888e-888 s"),
                             (self.step_label, "step 888,888,888"),
                             (self.compute_label, "8.88e+88 ms/step"),
                             (self.fps_label, "888.8 fps"),
                             (self.eta_label, "ETA 88 min 88 s"),
                             # the particle under a resting pointer is probed anew with every
                             # snapshot (longer texts are clipped; the tooltip has them all)
                             (self.probe_label, "#888,888 Workpiece: plastic strain 8.888e+88")):
            fixed_size(lab, longest, 90 if lab not in (self.eta_label, self.probe_label) else 0)
        bar.addPermanentWidget(self.probe_label)
        bar.addPermanentWidget(self.progress)
        bar.addPermanentWidget(self.eta_label)
        for lab in (self.time_label, self.step_label, self.count_label, self.compute_label,
                    self.fps_label, self.renderer_label):
            if lab.minimumWidth() != lab.maximumWidth():
                lab.setMinimumWidth(90)
            bar.addPermanentWidget(lab)
        self._progress_marks: list[tuple[float, float]] = []
        self._progress_started = False

    # --- commands -----------------------------------------------------------------------------

    def open_project(self, source) -> None:
        """Open a project file (JSON path), a project dict or a state file (HDF5, as Load
        state does) in the worker; errors go to the dialog. The export folder changes only
        once the file has loaded."""
        if not isinstance(source, dict) and is_state_file(source):
            self.load_state(source)
            return
        if not isinstance(source, dict) and Path(source).is_dir():
            self.open_replay(source)
            return
        self.stop()
        self._close_frames()
        if not isinstance(source, dict):
            source = str(source)
        self.statusBar().showMessage(f"loading {source if isinstance(source, str) else 'project'}")
        self._cmd_load.emit(source)

    def open_project_dialog(self) -> None:
        start = str(Path(self.project_path).parent) if self.project_path else "projects"
        path, _ = QFileDialog.getOpenFileName(
            self, "Open project or state", start,
            "Project or state files (*.json *.h5);;Project files (*.json);;"
            "State files (*.h5);;All files (*)")
        if path:
            self.open_project(path)

    # --- replay -------------------------------------------------------------------------------

    def open_replay(self, folder) -> None:
        """Replay an output folder (``chipsim run --out``, a sweep run's folder): its state
        files and frames on a time slider; errors go to the dialog."""
        self.stop()
        self.replay_stop()
        self._close_frames()
        self.statusBar().showMessage(f"opening {folder} for replay")
        self._cmd_replay_open.emit(str(folder))

    def open_replay_dialog(self) -> None:
        start = self._default_out("")
        folder = QFileDialog.getExistingDirectory(self, "Replay an output folder", start)
        if folder:
            self.open_replay(folder)

    def replay_seek(self, position: int) -> None:
        """Show step ``position`` of the replay (read in the worker; a request made while one
        is being read replaces the older one, so a dragged slider does not queue up files)."""
        if self.replay_index is None or not len(self.replay_index):
            return
        position = max(0, min(int(position), len(self.replay_index) - 1))
        self._replay_wanted = position
        if not self._replay_pending:
            self._replay_pending = True
            self._cmd_replay_show.emit(position)

    def replay_step(self, direction: int) -> None:
        self.replay_stop()
        base = self._replay_wanted if self._replay_wanted is not None else self.replay_position
        self.replay_seek(base + direction)

    def replay_play(self, direction: int) -> None:
        """Play forwards (+1) or backwards (-1) until the end, or until paused."""
        if self.replay_index is None:
            return
        self._replay_direction = 1 if direction > 0 else -1
        end = len(self.replay_index) - 1 if direction > 0 else 0
        if self.replay_position == end:                 # at the end: start over
            self.replay_seek(len(self.replay_index) - 1 - end)
        self._replay_timer.start()

    def replay_stop(self) -> None:
        self._replay_direction = 0
        self._replay_timer.stop()

    @property
    def replaying(self) -> bool:
        """The replay is playing (forwards or backwards)."""
        return self._replay_timer.isActive()

    def _replay_tick(self) -> None:
        if self._replay_pending or self.replay_index is None:
            return
        nxt = self.replay_position + self._replay_direction
        if not 0 <= nxt < len(self.replay_index):
            self.replay_stop()
            return
        self.replay_seek(nxt)

    def replay_resume_here(self) -> None:
        """Load the state file of the step shown and run on from it (leaves the replay)."""
        if self.replay_index is None or self.replay_position < 0:
            return
        entry = self.replay_index[self.replay_position]
        if entry.state is not None:
            self.load_state(entry.state)

    def _leave_replay(self) -> None:
        self.replay_stop()
        self.plotter.set_cursor(None)
        self.replay_index = None
        self.replay_position = -1
        self._replay_wanted = None
        self._replay_pending = False
        self.replay_bar.hide()
        self.view_stack.setCurrentWidget(self.view)

    @Slot(object, object)
    def _on_replay_opened(self, info, index) -> None:
        self.info = None                         # nothing to run: Start and Step are off
        self._update_enabled()
        self.parameters.set_project(None)
        self.replay_index = index
        self.replay_position = -1
        self._replay_pending = False
        self._replay_wanted = None
        self._replay_first = True
        self.replay_slider.blockSignals(True)
        self.replay_slider.setRange(0, len(index) - 1)
        self.replay_slider.setValue(0)
        self.replay_slider.blockSignals(False)
        self.replay_bar.show()
        self._replay_info = info
        # the run's own series (F'c and F't in a cutting scene), a cursor at the step shown
        self.plotter.load_run(info["source"], info["dim"], info.get("cutting"))
        self.out_folder = Path(info["source"])
        self._add_recent(info["source"])
        self.setWindowTitle(f"ChipSim - replay {Path(info['source']).name} ("
                            f"{info['states']} states, {info['frames']} frames)")
        self.statusBar().showMessage(
            f"replay of {info['source']}: {info['entries']} steps ({info['states']} state "
            f"files, {info['frames']} frames)", 8000)
        self.replay_opened.emit(info)
        self.replay_seek(0)

    @Slot(int, object, object)
    def _on_replay_frame(self, position: int, entry, snapshot) -> None:
        self._replay_pending = False
        if self.replay_index is None:
            return
        self.replay_position = position
        self.replay_slider.blockSignals(True)
        self.replay_slider.setValue(position)
        self.replay_slider.blockSignals(False)
        self.replay_label.setText(f"{entry.describe()}   {position + 1}/{len(self.replay_index)}")
        self.replay_resume.setEnabled(entry.state is not None)
        if snapshot is not None:
            self.view_stack.setCurrentWidget(self.view)
            first = self.snapshot is None or self._replay_first
            self._replay_first = False
            self.snapshot = snapshot
            self.view.set_snapshot(snapshot, refit=first)
            if first:
                self.view.preset = None
                self._refresh_views()
                self._fill_shown(snapshot, (self._replay_info or {}).get("bodies"))
            if set(snapshot.attributes()) != set(self._attribute_items()):
                self._set_attributes(snapshot)
            self.count_label.setText(f"{snapshot.n:,} particles")
        else:
            from PySide6.QtGui import QPixmap
            pix = QPixmap(str(entry.frame)) if entry.frame is not None else QPixmap()
            if pix.isNull():                   # a damaged state without a frame
                self.frame_label.setPixmap(QPixmap())
                self.frame_label.setText(f"step {entry.step:,}: nothing to show (the file "
                                         "could not be read)")
            else:
                self.frame_label.setPixmap(pix.scaled(
                    self.view_stack.size(), Qt.AspectRatioMode.KeepAspectRatio,
                    Qt.TransformationMode.SmoothTransformation))
            self.view_stack.setCurrentWidget(self.frame_label)
            self.count_label.setText("frame (picture)")
        self.time_label.setText(f"t = {entry.time:.6g} s" if entry.time is not None else "t = ?")
        self.step_label.setText(f"step {entry.step:,}")
        self.plotter.set_cursor(entry.time)
        if self._replay_wanted is not None and self._replay_wanted != position:
            self.replay_seek(self._replay_wanted)
        self.replay_shown.emit(position)

    def toggle_running(self) -> None:
        if self._running:
            self.stop()
        else:
            self.start()

    def start(self) -> None:
        if self.info is None:
            return
        self._cmd_start.emit()

    def stop(self) -> None:
        """Stop stepping: takes effect after the current step (at the latest the batch)."""
        self.worker.request_stop()

    def step_once(self) -> None:
        if self.info is not None and not self._running:
            self._cmd_step.emit()

    def run_steps(self, n: int) -> None:
        self._cmd_run_steps.emit(int(n))

    def reset(self) -> None:
        """Reload the project file (user guide 3.1)."""
        self.stop()
        self._close_frames()
        self._cmd_reset.emit()

    def save_state(self, path) -> None:
        """Save the full state (HDF5) from the worker thread; emits ``state_saved``."""
        self._cmd_save.emit(str(path))

    def save_state_dialog(self) -> None:
        self._file_dialog(QFileDialog.getSaveFileName, "Save state", "state.h5",
                          "ChipSim state (*.h5)", self.save_state)

    def load_state(self, path) -> None:
        """Resume from a state file (HDF5) in the worker; errors go to the dialog."""
        self.stop()
        self._close_frames()
        self._cmd_load_state.emit(str(path))

    def load_state_dialog(self) -> None:
        self._file_dialog(QFileDialog.getOpenFileName, "Load state", "",
                          "ChipSim state (*.h5);;All files (*)", self.load_state)

    def _file_dialog(self, ask, title: str, name: str, filters: str, then) -> None:
        """Ask for a file (``QFileDialog.getSaveFileName`` or ``getOpenFileName``) starting
        in the output folder at ``name``; ``then(path)`` unless cancelled."""
        path, _ = ask(self, title, self._default_out(name), filters)
        if path:
            then(path)

    def save_screenshot(self, path) -> Path:
        """Render the current view (with legend) and save it as PNG."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if self.view_stack.currentWidget() is self.frame_label:      # a replayed frame
            image = self.frame_label.grab().toImage()
        else:
            image = self.view.grab_image()
        if not image.save(str(path), "PNG"):
            raise OSError(f"{path}: could not write the screenshot")
        self.statusBar().showMessage(f"screenshot {path}", 5000)
        return path

    def grab_window(self):
        """The whole window as a QImage, with the view exactly as the screen shows it (legend
        and info text included: a plain ``grab()`` of the window takes the GL view's frame
        without what is painted over it)."""
        self.view.update()
        QApplication.processEvents()
        image = self.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
        if self.view.isVisible() and self.view.renderer is not None:
            frame = self.view.grab_image()
            painter = QPainter(image)
            painter.drawImage(QRect(self.view.mapTo(self, QPoint(0, 0)), self.view.size()),
                              frame)
            painter.end()
        return image

    def screenshot_dialog(self) -> None:
        name = f"screenshot_{self.snapshot.step:08d}.png" if self.snapshot else "screenshot.png"
        path, _ = QFileDialog.getSaveFileName(self, "Screenshot", self._default_out(name),
                                              "PNG image (*.png)")
        if path:
            try:
                self.save_screenshot(path)
            except OSError as err:
                self.show_error("Screenshot", str(err))

    def plot_csv_dialog(self) -> None:
        self._file_dialog(QFileDialog.getSaveFileName, "Plot data", "plot.csv", "CSV (*.csv)",
                          self.plotter.to_csv)

    def set_attribute(self, name: str) -> None:
        """Colour by attribute ``name`` (its key, e.g. "speed"; must be available). The list
        shows readable names with units (``chipsim.render.labels``)."""
        k = self.attribute_box.findData(name)
        if k < 0:
            raise ValueError(name)
        self.attribute_box.setCurrentIndex(k)

    def attribute(self) -> str:
        """The key of the attribute the view is coloured by."""
        return self.attribute_box.currentData() or "material"

    def set_view(self, preset: str) -> None:
        """Fit the camera with a preset (``chipsim.render.scene.PRESETS``: fit all, front,
        side, top, cutting zone), as the View list does."""
        self.view.set_preset(preset)
        self._refresh_views()

    def _refresh_views(self) -> None:
        from chipsim.render.scene import available_presets
        if self.snapshot is None:
            return
        self.view_box.blockSignals(True)
        self.view_box.clear()
        self.view_box.addItems(available_presets(self.snapshot))
        self.view_box.setCurrentText(self.view.current_preset())
        self.view_box.blockSignals(False)

    def set_renderer(self, kind: str) -> None:
        self.view.set_renderer(kind)
        self.renderer_box.setCurrentText(self.view.renderer_name)

    def set_frames(self, every: int, folder=None) -> None:
        """Export a frame every ``every`` steps (0: off) into ``folder`` (default
        out/<project>/frames): numbered PNGs, and an mp4 per run when imageio-ffmpeg is there."""
        if folder is not None and Path(folder) != self.frame_folder:
            self.frame_folder = Path(folder)
            self._close_frames()
        self.frames_every.setValue(max(int(every), 1))
        self.frames_box.setChecked(every > 0)
        self._on_frames()

    def _default_out(self, name: str) -> str:
        """Where exports go: out/<project> of the last project that loaded, the folder of a
        state file opened on its own; never the folder of a file that failed to open."""
        folder = self.out_folder or Path("out") / "chipsim"
        return str(folder / name) if name else str(folder)

    # --- worker events ------------------------------------------------------------------------

    @Slot(object, object)
    def _on_loaded(self, info, snapshot) -> None:
        if self.replay_index is not None:
            self._leave_replay()
        self.info = info
        self.plotter.loaded(snapshot, keep_history=info["kind"] == "state",
                            cutting=info.get("cutting"))
        self.view.reset_ranges()
        if info["source"]:
            self._add_recent(info["source"])
            if info["kind"] == "project":
                self.project_path = info["source"]
                self.out_folder = Path("out") / Path(info["source"]).stem
            elif self.project_path is None:
                self.out_folder = Path(info["source"]).parent
        title = Path(info["source"]).name if info["source"] else (
            "project" if info["kind"] == "project" else "state")
        self.setWindowTitle(f"ChipSim - {title} ({info['method']}, {info['dim']}D, "
                            f"solver {info['solver']})")
        if info["kind"] == "project":
            self.view.preset = None             # each scene opens with its own view
            if info.get("edited") and self._apply_pending is not None:
                self.parameters.applied(info.get("project") or self._apply_pending)
            elif not info.get("edited") or info.get("project") != self.parameters.base:
                self.parameters.set_project(info.get("project"), info["source"] or None)
        else:
            self.parameters.set_project(None)
        self._apply_pending = None
        self._fill_plot_quantities(snapshot)
        self._fill_shown(snapshot, info.get("bodies"))
        self._show(snapshot, refit=True)
        self._refresh_views()
        self._set_attributes(snapshot)
        for note in info["notes"]:
            self.statusBar().showMessage(note, 8000)
        self._update_enabled()
        self.worker.snapshot_consumed()
        self.project_loaded.emit(info)

    def _fill_plot_quantities(self, snapshot) -> None:
        """The plotter's quantities for this scene; the chosen one stays if the scene has it."""
        options = self.plotter.quantity_options(snapshot)
        names = [name for name, _t in options]
        keep = self.plotter.quantity if self.plotter.quantity in names else names[0]
        self.plot_quantity.blockSignals(True)
        self.plot_quantity.clear()
        for name, title in options:
            self.plot_quantity.addItem(title, name)
        self.plot_quantity.setCurrentIndex(names.index(keep))
        self.plot_quantity.blockSignals(False)
        self.plotter.set_quantity(keep, options[names.index(keep)][1])

    def _on_plot_quantity(self, index: int) -> None:
        if index >= 0:
            self.plotter.set_quantity(self.plot_quantity.itemData(index),
                                      self.plot_quantity.itemText(index))

    @Slot(object, object)
    def _on_snapshot(self, snapshot, stats) -> None:
        import time as _time
        self._snapshot_at = _time.perf_counter()
        self._last_stats = stats
        if stats.get("series"):
            self.plotter.add_series(stats["series_columns"], stats["series"])
        if stats.get("frame") and self.frames is not None:
            self._write_frame(snapshot)
        self._show(snapshot)
        # the next snapshot is asked for once this one is drawn, after a rest as long as the
        # drawing took (the GUI thread spends at most half its time painting); a hidden view
        # paints nothing, so a fallback timer asks anyway
        self._awaiting_paint = True
        self._release_timer.start(FALLBACK_RELEASE_MS)

    def _on_frame_swapped(self) -> None:
        """The window with the new snapshot is on the screen: rest ``paint_rest`` times what
        it cost, then ask for the next one. (paintGL's own time would miss the composition
        of the window and the software rasteriser's work, most of a frame under llvmpipe.)"""
        if self._awaiting_paint:
            import time as _time
            self._awaiting_paint = False
            self.last_frame_cost_ms = 1e3 * (_time.perf_counter() - self._snapshot_at)
            self._release_timer.start(int(min(self.paint_rest * self.last_frame_cost_ms,
                                              FALLBACK_RELEASE_MS)))

    def _show(self, snapshot, refit: bool = False) -> None:
        self.snapshot = snapshot
        self.view.set_snapshot(snapshot, refit=refit)
        self.plotter.add(snapshot)
        self.time_label.setText(f"t = {snapshot.time:.6g} s")
        self.step_label.setText(f"step {snapshot.step:,}")
        self.count_label.setText(f"{snapshot.n:,} particles")
        sec = self._last_stats.get("step_seconds")
        if sec:
            self.compute_label.setText(f"{1e3 * sec:.3g} ms/step")
        self._update_progress(snapshot.time)
        self._update_fps()
        if set(snapshot.attributes()) != set(self._attribute_items()):
            self._set_attributes(snapshot)
        self.snapshot_shown.emit(snapshot)

    def _on_probed(self, index: int, rows) -> None:
        """The particle under the pointer: its number, material and the value it is coloured
        by in the status bar, all its values in the tooltip."""
        self.probe_rows = list(rows)
        if index < 0 or not rows:
            self.probe_label.setText("")
            self.probe_label.setToolTip("the particle under the mouse pointer")
            return
        values = dict(rows)
        from chipsim.render.labels import attribute_label
        label, _unit = attribute_label(self.snapshot, self.attribute())
        shown = values.get(label) or values.get(f"|{label}|")
        text = f"{values['particle'].split(' ')[0]} {values['material']}"
        if shown and self.attribute() != "material":
            text += f": {label} {shown}"
        self.probe_label.setText(text)
        self.probe_label.setToolTip("\n".join(f"{k}: {v}" for k, v in rows))

    #: the ETA is the time left at the speed of the last this many wall seconds
    ETA_WINDOW_S = 20.0

    def _update_progress(self, t: float) -> None:
        """Progress bar t / maxSimulationTime and the estimated wall time left (ETA) at the
        simulated time per wall second of the recent snapshots while running."""
        import time as _time
        end = float((self.info or {}).get("end_time") or 0.0)
        if end <= 0.0:
            self.progress.hide()
            self.eta_label.setText("")
            return
        self.progress.show()
        self.progress.setValue(int(round(1000 * min(max(t / end, 0.0), 1.0))))
        self.progress.setToolTip(f"t = {t:.6g} s of maxSimulationTime {end:g} s")
        now = _time.perf_counter()
        marks = self._progress_marks
        if not self._running or (marks and t < marks[-1][1]):
            marks.clear()
            self._progress_started = False
        if self._running:
            if not self._progress_started:
                # the first snapshot after Start: the interval from it to the next holds the
                # start-up (the first batches and paints, slower than the run): measure from
                # the second one
                self._progress_started = True
            else:
                marks.append((now, t))
            while len(marks) > 2 and now - marks[0][0] > self.ETA_WINDOW_S:
                marks.pop(0)
        self.eta_label.setText(self.eta_text(t, end))

    def eta_text(self, t: float, end: float) -> str:
        """'ETA 3 min 20 s' (time left to maxSimulationTime at the speed since the second
        snapshot after Start, over the last ``ETA_WINDOW_S``), 'done' at the end, '' when not
        running or not yet measurable."""
        if t >= end * (1.0 - 1e-9):
            return "done"
        marks = self._progress_marks
        if not self._running or len(marks) < 2:
            return ""
        (w0, t0), (w1, t1) = marks[0], marks[-1]
        if w1 - w0 < 0.2 or t1 <= t0:
            return ""
        return f"ETA {format_duration((end - t) * (w1 - w0) / (t1 - t0))}"

    @Slot(bool)
    def _on_running(self, running: bool) -> None:
        self._running = running
        self.start_button.setText("Stop" if running else "Start")
        self.act_start.setText("Stop" if running else "Start")
        if not running:
            self._flush_frames()
        self._update_enabled()

    @Slot(int)
    def _on_steps_done(self, step: int) -> None:
        self.steps_finished.emit(step)

    @Slot(str)
    def _on_finished(self, message: str) -> None:
        self.statusBar().showMessage(message, 15000)

    @Slot(str)
    def _on_saved(self, path: str) -> None:
        self.statusBar().showMessage(f"saved {path}", 5000)
        self.state_saved.emit(path)

    def _on_renderer(self, name: str, note: str) -> None:
        self.renderer_label.setText(f"{name} renderer")
        self.renderer_box.setCurrentText(name)
        if note:                        # a fallback (auto -> legacy): the status bar and stderr
            self.statusBar().showMessage(note, 8000)
            print(f"chipsim: {note}", file=sys.stderr)

    @Slot(str, str)
    def show_error(self, title: str, message: str) -> None:
        """Show an error in a (non-blocking) dialog; the window stays usable."""
        self.errors.append((title, message))
        if self._apply_pending is not None and title == "Cannot open the project":
            self._apply_pending = None
            self.parameters.apply_failed(message)
        if self.interactive_errors:
            box = QMessageBox(QMessageBox.Icon.Critical, title, message,
                              QMessageBox.StandardButton.Ok, self)
            box.setWindowModality(Qt.WindowModality.WindowModal)
            box.open()
            self.error_dialog = box
        else:
            print(f"chipsim: error: {message}", file=sys.stderr)
        self.statusBar().showMessage(f"{title}: {message.splitlines()[0] if message else ''}",
                                     8000)
        self.error_shown.emit(title, message)

    # --- controls -----------------------------------------------------------------------------

    def _attribute_items(self) -> list[str]:
        """The attribute keys in the list (its texts are readable names with units)."""
        return [self.attribute_box.itemData(i) for i in range(self.attribute_box.count())]

    def _set_attributes(self, snapshot) -> None:
        from chipsim.render.labels import attribute_text
        current = self.attribute_box.currentData()
        self.attribute_box.blockSignals(True)
        self.attribute_box.clear()
        names = snapshot.attributes()
        for name in names:
            self.attribute_box.addItem(attribute_text(snapshot, name), name)
            self.attribute_box.setItemData(self.attribute_box.count() - 1, name,
                                           Qt.ItemDataRole.ToolTipRole)
        self.attribute_box.setCurrentIndex(
            self.attribute_box.findData(current if current in names else "material"))
        self.attribute_box.blockSignals(False)
        self._on_attribute(self.attribute_box.currentData())

    def _on_attribute(self, name: str) -> None:
        if name:
            vmin, vmax = self.fixed_ranges.get(name, (None, None))
            self.view.update_settings(attribute=name, vmin=vmin, vmax=vmax)
            self._show_fixed_range(name)

    # --- fixed colour ranges ------------------------------------------------------------------

    def _range_unit(self, name: str) -> str:
        if self.snapshot is None or not name:
            return ""
        from chipsim.render.labels import attribute_label
        return attribute_label(self.snapshot, name)[1]

    def _show_fixed_range(self, name: str) -> None:
        """The fields show the fixed ends of attribute ``name`` (empty: automatic), its unit;
        off for materials (categories have no range)."""
        vmin, vmax = self.fixed_ranges.get(name, (None, None))
        for edit, v in ((self.range_min, vmin), (self.range_max, vmax)):
            edit.setText("" if v is None else f"{v:.10g}")
        unit = self._range_unit(name)
        self.range_unit.setText(f"[{unit}]" if unit else "")
        scalar = bool(name) and name != "material" and (
            self.snapshot is None or self.snapshot.kind(name) != "category")
        for w in (self.range_min, self.range_max, self.range_fix, self.range_auto):
            w.setEnabled(scalar)
        self.range_message.hide()

    def set_fixed_range(self, vmin="", vmax="") -> bool:
        """Type ``vmin`` and ``vmax`` (numbers or texts; "" or None: automatic) into the range
        fields and fix them, as Return does. Returns whether the range was taken."""
        for edit, v in ((self.range_min, vmin), (self.range_max, vmax)):
            edit.setText("" if v is None else str(v))
        return self.apply_fixed_range()

    def apply_fixed_range(self) -> bool:
        """Fix the colour range of the current attribute to the fields' numbers (an empty
        field: that end automatic). An entry that is not a finite number, or min >= max, is
        refused with a message under the fields and in the status bar; the view keeps its
        range. Returns whether the range was taken."""
        name = self.attribute()
        unit = self._range_unit(name)
        ends = []
        for edit, end in ((self.range_min, "min"), (self.range_max, "max")):
            text = edit.text().strip()
            if not text:
                ends.append(None)
                continue
            try:
                value = float(text)
            except ValueError:
                return self._refuse_range(f"{end} {text!r} is not a number")
            if value != value or value in (float("inf"), float("-inf")):
                return self._refuse_range(f"{end} {text!r} is not a finite number")
            ends.append(value)
        vmin, vmax = ends
        if vmin is not None and vmax is not None and not vmin < vmax:
            u = f" {unit}" if unit else ""
            return self._refuse_range(f"min {vmin:g}{u} must be below max {vmax:g}{u}")
        if vmin is None and vmax is None:
            self.fixed_ranges.pop(name, None)
        else:
            self.fixed_ranges[name] = (vmin, vmax)
        self.range_message.hide()
        self.view.update_settings(vmin=vmin, vmax=vmax)
        if vmin is None and vmax is None:
            self.statusBar().showMessage("colour range: automatic", 5000)
        else:
            lo = "auto" if vmin is None else f"{vmin:g}"
            hi = "auto" if vmax is None else f"{vmax:g}"
            self.statusBar().showMessage(f"colour range fixed: {lo} to {hi} {unit}".rstrip(),
                                         5000)
        return True

    def _refuse_range(self, why: str) -> bool:
        message = f"colour range refused: {why}; the view keeps its range"
        self.range_message.setText(message)
        self.range_message.show()
        self.statusBar().showMessage(message, 8000)
        self.range_refused.emit(message)
        return False

    def _fill_shown(self, snapshot, bodies) -> None:
        """The Show list: every body, then every material, ticked unless hidden before (a
        Reset or an Apply keeps what the user hid)."""
        hidden = {(it.data(Qt.ItemDataRole.UserRole)) for it in self._shown_items()
                  if it.checkState() != Qt.CheckState.Checked}
        self.shown_list.blockSignals(True)
        self.shown_list.clear()
        entries = [("body", k, f"body: {name}") for k, name in enumerate(bodies or [])]
        entries += [("material", name, f"material: {name}")
                    for name in snapshot.material_names]
        for kind, key, text in entries:
            item = QListWidgetItem(text)
            item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
            item.setData(Qt.ItemDataRole.UserRole, (kind, key))
            item.setCheckState(Qt.CheckState.Unchecked if (kind, key) in hidden
                               else Qt.CheckState.Checked)
            self.shown_list.addItem(item)
        self.shown_list.blockSignals(False)
        rows = max(min(self.shown_list.count(), 6), 1)     # as tall as its rows, up to six
        self.shown_list.setFixedHeight(rows * max(self.shown_list.sizeHintForRow(0), 16)
                                       + 2 * self.shown_list.frameWidth() + 4)
        self._on_shown()

    def _shown_items(self) -> list:
        return [self.shown_list.item(k) for k in range(self.shown_list.count())]

    def set_shown(self, kind: str, name, on: bool) -> None:
        """Show or hide a body (``kind`` "body", its name or index) or a material
        ("material", its name), as ticking it in the Show list does."""
        for item in self._shown_items():
            k, key = item.data(Qt.ItemDataRole.UserRole)
            if k == kind and (key == name or item.text() == f"{kind}: {name}"):
                item.setCheckState(Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)
                return
        raise ValueError(f"no {kind} {name!r} in this scene")

    def _on_shown(self) -> None:
        off = [item.data(Qt.ItemDataRole.UserRole) for item in self._shown_items()
               if item.checkState() != Qt.CheckState.Checked]
        self.view.update_settings(
            hidden_bodies=frozenset(int(key) for kind, key in off if kind == "body"),
            hidden_materials=frozenset(key for kind, key in off if kind == "material"))

    def _on_range_mode(self, on: bool) -> None:
        if on:
            self.view.ranges.reset()
        self.view.update_settings(range_mode="global" if on else "local")

    def _on_free_camera(self, on: bool) -> None:
        if self.view.camera is not None:
            self.view.camera.set_free(on)
            self.view.update()

    def _on_clip(self, *_args) -> None:
        diameter = 0.0
        if self.snapshot is not None and self.snapshot.n:
            import numpy as np
            diameter = 2.0 * float(np.median(self.snapshot.radius))
        self.view.update_settings(clip=self.clip.isChecked(),
                                  clip_axis=self.clip_axis.currentIndex(),
                                  clip_center=self.clip_pos.value() / 1000.0,
                                  clip_thickness=self.clip_layers.value() * diameter or None)

    def _update_enabled(self) -> None:
        loaded = self.info is not None
        for w in (self.start_button, self.act_start, self.act_save, self.act_reset,
                  self.reset_button):
            w.setEnabled(loaded)
        for w in (self.step_button, self.act_step):
            w.setEnabled(loaded and not self._running)

    def _update_fps(self) -> None:
        """The frame rate in the status bar: every half second while idle (camera moves), with
        each snapshot while running (``_show``), so a run adds no repaint of its own."""
        text = f"{self.view.fps():.1f} fps"
        if text != self.fps_label.text():          # a repaint composes the whole window
            self.fps_label.setText(text)

    # --- frames -------------------------------------------------------------------------------

    def _on_frames(self, *_args) -> None:
        on = self.frames_box.isChecked()
        every = self.frames_every.value() if on else 0
        if not on:
            self._close_frames()
        elif self.frames is None:
            self._open_frames()
        self._cmd_frame_every.emit(every)

    def _write_frame(self, snapshot) -> None:
        from chipsim.render.offscreen import from_qimage
        if self.frames is None:
            return
        self.view.set_snapshot(snapshot)
        qimg = self.view.grab_image()
        size = self.frames.size
        if size is not None and (qimg.width(), qimg.height()) != size:
            # the window was resized during the run: a video has one frame size
            qimg = qimg.scaled(size[0], size[1], Qt.AspectRatioMode.IgnoreAspectRatio,
                               Qt.TransformationMode.SmoothTransformation)
        image = from_qimage(qimg)
        try:
            self.frames.add(image, snapshot.step)
        except Exception as err:                            # noqa: BLE001 (disk full...)
            self.show_error("Frame export", str(err))
            self.frames_box.setChecked(False)

    def _open_frames(self) -> None:
        from chipsim.render.offscreen import FrameWriter
        folder = self.frame_folder or Path(self._default_out("frames"))
        self.frames = FrameWriter(folder)

    def _flush_frames(self) -> None:
        """Finish the mp4 at a stop (a new start continues with a new writer)."""
        if self.frames is not None:
            self.frames.close()
            self.frames = None
        if self.frames_box.isChecked():
            self._open_frames()

    def _close_frames(self) -> None:
        if self.frames is not None:
            self.frames.close()
            self.frames = None

    # --- recent files -------------------------------------------------------------------------

    def recent_files(self) -> list[str]:
        value = self.qsettings.value("recentFiles", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def _add_recent(self, path: str) -> None:
        path = str(Path(path).resolve())
        files = [p for p in self.recent_files() if p != path]
        files.insert(0, path)
        self.qsettings.setValue("recentFiles", files[:MAX_RECENT])
        self.qsettings.sync()
        self._refresh_recent()

    def _refresh_recent(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for path in files:
            act = self.recent_menu.addAction(path)
            act.triggered.connect(lambda _checked=False, p=path: self.open_project(p))
        self.recent_menu.setEnabled(bool(files))

    # --- shutdown -----------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Finish the frames and join the worker thread (idempotent)."""
        self._close_frames()
        self.worker_thread.shutdown()

    def closeEvent(self, event) -> None:
        self.shutdown()
        super().closeEvent(event)


def fixed_size(label, longest: str, min_width: int = 0) -> None:
    """Give ``label`` the fixed size of the text ``longest`` in its font (at least
    ``min_width`` pixels wide): Qt then skips the layout request a new text would post
    (``QWidget::updateGeometry`` does nothing for a widget whose minimum and maximum sizes are
    equal); a longer text is clipped."""
    text = label.text()
    label.setText(longest)
    hint = label.sizeHint()
    label.setText(text)
    label.setFixedSize(max(hint.width() + 4, min_width), hint.height())


def format_duration(seconds: float) -> str:
    """'45 s', '3 min 20 s', '2 h 05 min', '3 d 4 h' (wall time, for the ETA)."""
    s = max(float(seconds), 0.0)
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60):02d} s"
    if s < 86400:
        return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"
    return f"{int(s // 86400)} d {int(s % 86400 // 3600)} h"


def _parse_size(size) -> tuple[int, int] | None:
    if not size:
        return None
    if isinstance(size, str):
        from chipsim.errors import ChipSimError
        try:
            w, h = (int(v) for v in size.lower().split("x"))
        except ValueError:
            raise ChipSimError(f"--size: expected WIDTHxHEIGHT such as 1024x768, got "
                               f"{size!r}") from None
        if w < 1 or h < 1:
            raise ChipSimError(f"--size: width and height must be positive, got {size!r}")
        return w, h
    return int(size[0]), int(size[1])


def is_state_file(path) -> bool:
    """A ChipSim state file (HDF5 signature), not a project (JSON)."""
    from chipsim.io.hdf5_state import _has_hdf5_signature
    try:
        return Path(path).is_file() and _has_hdf5_signature(Path(path))
    except OSError:
        return False


def check_writable(path, option: str = "--screenshot") -> Path:
    """Raise ChipSimError unless a file can be written at ``path`` (its folder is made)."""
    from chipsim.errors import ChipSimError
    p = Path(path)
    if p.is_dir():
        raise ChipSimError(f"{option} {path}: is a folder; give a file name such as "
                           f"{p / 'view.png'}")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        existed = p.exists()
        with open(p, "ab"):
            pass
        if not existed:
            p.unlink()
    except OSError as err:
        raise ChipSimError(f"{option} {path}: cannot write a file there "
                           f"({err.strerror or err})") from None
    return p


def check_display() -> None:
    """Raise ChipSimError when Qt would find no display (instead of aborting the process)."""
    from chipsim.errors import ChipSimError
    platform = os.environ.get("QT_QPA_PLATFORM", "")
    if platform.startswith(("offscreen", "minimal")):
        raise ChipSimError(f"QT_QPA_PLATFORM={platform} gives no OpenGL context: the GUI needs "
                           "a display (run it under xvfb-run on a machine without a screen)")
    if not platform and sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise ChipSimError("no display (DISPLAY is not set): run `xvfb-run -a chipsim gui ...` "
                           "on a machine without a screen")


def run_gui(project=None, steps: int | None = None, screenshot=None, renderer: str = "auto",
            color_by: str | None = None, size=None, frames_every: int = 0,
            frames_dir=None, whole_window: bool = False, plotter: bool = False) -> int:
    """Open the main window on a project, a state file or an output folder (replay); with
    ``steps``/``screenshot``: run, save a picture and exit (a folder: the picture of its first
    step).

    ``whole_window``: the screenshot shows the whole window, not only the render view;
    ``plotter``: show the plotter panel.

    The arguments are checked before any window or thread exists (a bad one raises
    ChipSimError: one line, exit code 2). In scripted mode every error, including one in the
    window's own code, ends the event loop: it never hangs, and the worker thread is always
    joined before returning. Returns the exit code (0; 2 after an error in scripted mode).
    """
    from chipsim.errors import ChipSimError
    if renderer not in ("auto", "modern", "legacy"):
        raise ChipSimError(f"--renderer: choose auto, modern or legacy, not {renderer!r}")
    wh = _parse_size(size)
    scripted = steps is not None or screenshot is not None
    if steps is not None and steps < 0:
        raise ChipSimError(f"--steps: expected a number of steps >= 0, got {steps}")
    if scripted and not project:
        raise ChipSimError("chipsim gui: --steps/--screenshot need a PROJECT or STATE file")
    if whole_window and not screenshot:
        raise ChipSimError("--whole-window: only with --screenshot FILE")
    folder = bool(project) and not isinstance(project, dict) and Path(project).is_dir()
    if project and not isinstance(project, dict) and not folder and not Path(project).is_file():
        raise ChipSimError(f"{project}: no such file or folder")
    if folder:
        if steps:
            raise ChipSimError(f"--steps: {project} is an output folder to replay, there are "
                               "no steps to run (open one of its state files to run on)")
        from chipsim.gui.replay import ReplayIndex
        ReplayIndex.scan(project)           # nothing to replay: one line, exit 2
    if screenshot:
        screenshot = check_writable(screenshot)
    check_display()
    app = QApplication.instance() or QApplication(["chipsim"])
    app.setApplicationName("ChipSim")
    win = MainWindow(renderer=renderer, interactive_errors=not scripted)
    code = {"value": 0}
    old_hook = sys.excepthook

    def crashed(kind, value, tb):
        # an exception in a slot of the window: Qt would print it and go on waiting
        old_hook(kind, value, tb)
        code["value"] = 1
        app.exit(1)

    try:
        if wh:
            win.view.setFixedSize(*wh)

        def fail(_title, _message):
            if scripted:
                code["value"] = 2
                app.exit(2)

        def apply_color(_info=None):
            if color_by and win.snapshot is not None:
                snap = win.snapshot
                if color_by not in snap.attributes():
                    win.show_error("--color-by", snap.unknown_message(color_by))
                    return False
                win.set_attribute(color_by)
            return True

        def save(path):
            if whole_window:
                image = win.grab_window()
                if not image.save(str(path), "PNG"):
                    raise OSError(f"{path}: could not write the screenshot")
            else:
                win.save_screenshot(path)

        def shoot():
            try:
                save(screenshot)
            except OSError as err:
                print(f"chipsim: error: --screenshot {err}", file=sys.stderr)
                code["value"] = 2
                app.exit(2)
                return
            shown = win.snapshot.step if win.snapshot is not None else "-"
            print(f"wrote {screenshot} ({win.view.renderer_name} renderer, step {shown})")
            app.exit(code["value"])

        def finish(_step=None):
            if screenshot:
                QTimer.singleShot(0, shoot)     # let the last snapshot reach the view first
            else:
                app.exit(code["value"])

        def loaded(_info):
            if not apply_color():
                return
            if frames_every:
                win.set_frames(frames_every, frames_dir)
            if scripted:
                if steps:
                    win.run_steps(steps)
                else:
                    finish()

        if scripted:
            sys.excepthook = crashed
            win.error_shown.connect(fail)
            win.steps_finished.connect(finish)
            if folder:                  # a replay: the picture of its first step
                win.replay_shown.connect(lambda _k: apply_color() and finish())
        win.project_loaded.connect(loaded)
        win.show_plotter.setChecked(bool(plotter))
        win.show()
        if project:
            win.open_project(project)
        rc = app.exec()
    finally:
        sys.excepthook = old_hook
        win.shutdown()
        win.close()
    return int(rc if rc else code["value"])
