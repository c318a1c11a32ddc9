"""The parameter panel (issue 16): the project's keys, edited in the window.

Every key comes from ``chipsim.parameters`` (type, unit, default, bounds, description) and is
grouped by the sections of ``docs/project-files.md`` (``chipsim.docs.SECTIONS``); nothing is
declared here. The panel shows the sections the scene uses (all, runs, its family, its method)
and any other section the file sets a key of.

A field holds the key's JSON value as text (a string, a material or an enum without quotes);
an empty field means the default, shown greyed in the field with the unit beside it. Whatever is
typed is checked by the project reader itself (``chipsim.project.parse_project``), so a bad
value gets the message ``chipsim info`` would print, next to its field (each changed field is
checked on its own, then all of them together). Text that is not JSON is passed on as a string
(the reader then says ``expected a number, got "abc"``).

Apply hands the edited project (the file's dict with the changed keys replaced, every other key
as the user wrote it) to the window, which rebuilds the scene as Reset does; an invalid project
is refused and the scene stays as it is. Save as writes that dict as JSON.
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QFrame,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QScrollArea,
    QVBoxLayout,
    QWidget,
)

from chipsim.docs import SECTIONS
from chipsim.errors import ChipSimError, ProjectError
from chipsim.gui.widgets import button
from chipsim.parameters import BY_KEY, DERIVED, PARAMS, RENAMED, Param

#: types whose text is taken as is (no JSON quotes)
TEXT_TYPES = ("str", "material", "enum")
ERROR_STYLE = "color: #c0392b"
#: wait this long after the last keystroke before checking [ms]
CHECK_DELAY_MS = 250


def default_text(p: Param) -> str:
    """The default as the field shows it when empty."""
    if p.default is None:
        return "required"
    if p.default == "library":
        return "material library"
    if p.default == DERIVED:
        return "derived"
    return value_text(p, p.default)


def value_text(p: Param, value) -> str:
    if p.type in TEXT_TYPES and isinstance(value, str):
        return value
    return json.dumps(value)


def text_value(p: Param, text: str):
    """Field text -> JSON value (``None``: the key is left out, the default applies)."""
    text = text.strip()
    if not text:
        return None
    if p.type in TEXT_TYPES:
        return text
    try:
        return json.loads(text)
    except ValueError:
        return text          # the reader names the type it expected


def error_field(err: ProjectError) -> str | None:
    """The top-level key of a reader error (``densityTable[0].value`` -> ``densityTable``)."""
    if not err.key:
        return None
    top = re.split(r"[.\[]", err.key, maxsplit=1)[0]
    return RENAMED.get(top, top)


def sections_for(data: dict) -> list[str]:
    """The sections a project uses: all, run, its family's and its method's, and any section
    the project sets a key of."""
    scene = data.get("sceneType")
    wanted = {"all", "run"}
    if isinstance(scene, str) and "_" in scene:
        method, family = scene.split("_", 1)
        wanted |= {family.lower(), method.lower()}
    for key in data:
        p = BY_KEY.get(RENAMED.get(key, key))
        if p is not None:
            wanted.add(p.section)
    return [s for s, _title in SECTIONS if s in wanted]


class _Field:
    """One key's row: name, editor, unit, message."""

    def __init__(self, p: Param, on_edit):
        self.param = p
        self.initial = ""
        if p.type in ("enum", "bool"):
            box = QComboBox()
            box.setEditable(True)
            box.addItem("")
            box.addItems([str(c) for c in p.choices] if p.type == "enum" else ["true", "false"])
            box.lineEdit().setPlaceholderText(f"default: {default_text(p)}")
            box.lineEdit().textEdited.connect(on_edit)
            box.activated.connect(on_edit)
            self.editor = box
            self.line = box.lineEdit()
        else:
            self.line = self.editor = QLineEdit()
            self.line.setPlaceholderText(f"default: {default_text(p)}")
            self.line.textEdited.connect(on_edit)
        self.editor.setToolTip(f"{p.key} ({p.type}"
                               + (f", {p.unit}" if p.unit else "") + f"): {p.description}")
        self.editor.setMinimumWidth(170)
        self.label = QLabel(p.key)
        self.label.setToolTip(p.description)
        self.unit = QLabel(p.unit)
        self.unit.setMinimumWidth(40)
        self.message = QLabel("")
        self.message.setWordWrap(True)
        self.message.setStyleSheet(ERROR_STYLE)
        self.message.hide()

    def text(self) -> str:
        return self.line.text()

    def set_text(self, text: str) -> None:
        if isinstance(self.editor, QComboBox):
            self.editor.setCurrentText(text)
        else:
            self.line.setText(text)
        self.line.setCursorPosition(0)          # a long value shows its beginning

    def changed(self) -> bool:
        return self.text().strip() != self.initial.strip()

    def set_message(self, text: str) -> None:
        self.message.setText(text)
        self.message.setVisible(bool(text))
        self.label.setStyleSheet(ERROR_STYLE if text else "")
        self.label.setText(self.param.key + (" *" if self.changed() else ""))


class ParameterPanel(QWidget):
    """The parameter panel. ``apply_requested(data)``: a valid edited project to build;
    ``saved(path)`` after Save as."""

    apply_requested = Signal(object)
    saved = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.base: dict | None = None        # the project the scene was built from
        self.path: str | None = None         # its file (None: a dict from a script)
        self.fields: dict[str, _Field] = {}
        self.groups: dict[str, QGroupBox] = {}
        self._check_timer = QTimer(self)
        self._check_timer.setSingleShot(True)
        self._check_timer.setInterval(CHECK_DELAY_MS)
        self._check_timer.timeout.connect(self.check)

        col = QVBoxLayout(self)
        col.setContentsMargins(4, 4, 4, 4)
        self.source_label = QLabel("no project")
        self.source_label.setWordWrap(True)
        col.addWidget(self.source_label)
        self.filter = QLineEdit()
        self.filter.setPlaceholderText("filter keys (e.g. sample, feed)")
        self.filter.setClearButtonEnabled(True)
        self.filter.textChanged.connect(self._apply_filter)
        col.addWidget(self.filter)
        self.scroll = QScrollArea()
        self.scroll.setWidgetResizable(True)
        self.scroll.setFrameShape(QFrame.Shape.NoFrame)
        self.scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        col.addWidget(self.scroll, 1)
        self.summary = QLabel("")
        self.summary.setWordWrap(True)
        self.summary.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        col.addWidget(self.summary)
        row = QHBoxLayout()
        self.apply_button = button("Apply", self.apply,
                                   "rebuild the scene with these values (as Reset does)")
        self.revert_button = button("Revert", self.revert,
                                    "back to the values the scene was built with")
        self.save_button = button("Save as...", self.save_as_dialog,
                                  "write the project with these values as JSON")
        for b in (self.apply_button, self.revert_button, self.save_button):
            row.addWidget(b)
        col.addLayout(row)
        self._build([])
        self._update_buttons()

    # --- building -----------------------------------------------------------------------------

    def _build(self, sections: list[str]) -> None:
        inner = QWidget()
        vbox = QVBoxLayout(inner)
        vbox.setContentsMargins(0, 0, 0, 0)
        self.fields, self.groups = {}, {}
        titles = dict(SECTIONS)
        for section in sections:
            params = [p for p in PARAMS if p.section == section]
            if not params:
                continue
            box = QGroupBox(titles[section])
            grid = QGridLayout(box)
            grid.setColumnStretch(1, 1)
            r = 0
            for p in params:
                f = _Field(p, self._edited)
                self.fields[p.key] = f
                grid.addWidget(f.label, r, 0)
                grid.addWidget(f.editor, r, 1)
                grid.addWidget(f.unit, r, 2)
                grid.addWidget(f.message, r + 1, 0, 1, 3)
                r += 2
            self.groups[section] = box
            vbox.addWidget(box)
        vbox.addStretch(1)
        self.scroll.setWidget(inner)
        # wide enough for the key, the field and the unit (no horizontal scrolling)
        width = inner.sizeHint().width() + self.scroll.verticalScrollBar().sizeHint().width()
        self.scroll.setMinimumWidth(max(width, 300))
        self._apply_filter(self.filter.text())

    def set_project(self, data: dict | None, path: str | None = None) -> None:
        """Show a project (the dict as read from its file) that the scene was built from."""
        self.base = copy.deepcopy(data) if isinstance(data, dict) else None
        self.path = str(path) if path else None
        if self.base is None:
            self.source_label.setText("no project (a state file or a replay: open its project "
                                      "to edit its parameters)")
            self._build([])
        else:
            self.source_label.setText(f"{self.path or '(project from a script)'}")
            self._build(sections_for(self.base))
            self.revert()
        self.summary.setText("")
        self._update_buttons()

    def revert(self) -> None:
        """Fields back to the project the scene was built from."""
        if self.base is None:
            return
        given = {RENAMED.get(k, k): v for k, v in self.base.items()}
        for key, f in self.fields.items():
            f.initial = value_text(f.param, given[key]) if key in given else ""
            f.set_text(f.initial)
            f.set_message("")
        self.summary.setText("")
        self._update_buttons()

    # --- values -------------------------------------------------------------------------------

    def field(self, key: str) -> _Field:
        return self.fields[key]

    def set_text(self, key: str, text: str) -> None:
        """Type ``text`` into the field of ``key`` (as a user would) and check it."""
        self.fields[key].set_text(text)
        self._edited()
        self.check()

    def message(self, key: str) -> str:
        return self.fields[key].message.text()

    def changed_keys(self) -> list[str]:
        return [k for k, f in self.fields.items() if f.changed()]

    def _with(self, keys) -> dict:
        data = copy.deepcopy(self.base or {})
        for key in keys:
            f = self.fields[key]
            for old, new in RENAMED.items():
                if new == key:
                    data.pop(old, None)
            value = text_value(f.param, f.text())
            if value is None:
                data.pop(key, None)
            else:
                data[key] = value
        return data

    def values(self) -> dict:
        """The edited project: the file's dict with the changed keys replaced (an emptied field
        removes its key), every other key as it was."""
        return self._with(self.changed_keys())

    def _parse(self, data: dict):
        from chipsim.project import parse_project
        return parse_project(data, source=self.path or "(project)")

    # --- checking -----------------------------------------------------------------------------

    def _edited(self, *_args) -> None:
        self._check_timer.start()
        self._update_buttons()

    def check(self) -> str | None:
        """Check every changed field on its own and then all together with the project
        reader; messages go next to their fields. Returns the first message, None if valid."""
        self._check_timer.stop()
        if self.base is None:
            return None
        changed = self.changed_keys()
        messages: dict[str, str] = {}
        for key in changed:
            try:
                self._parse(self._with([key]))
            except ProjectError as err:
                messages.setdefault(error_field(err) or key, str(err))
        first = None
        try:
            self._parse(self._with(changed))
        except ProjectError as err:
            first = str(err)
            where = error_field(err)
            if where in self.fields and where not in messages:
                messages[where] = first
        for key, f in self.fields.items():
            f.set_message(messages.get(key, ""))
        if first is None and messages:
            first = next(iter(messages.values()))
        if first:
            self.summary.setStyleSheet(ERROR_STYLE)
            self.summary.setText(first)
        else:
            self.summary.setStyleSheet("")
            n = len(changed)
            self.summary.setText(f"{n} changed key{'s' if n != 1 else ''}, valid" if n else "")
        self._update_buttons()
        return first

    def _update_buttons(self) -> None:
        has = self.base is not None
        self.apply_button.setEnabled(has)
        self.save_button.setEnabled(has)
        self.revert_button.setEnabled(has and bool(self.changed_keys()))

    def _apply_filter(self, text: str) -> None:
        text = text.strip().lower()
        for section, box in self.groups.items():
            shown = 0
            for key, f in self.fields.items():
                if f.param.section != section:
                    continue
                on = not text or text in key.lower()
                for w in (f.label, f.editor, f.unit):
                    w.setVisible(on)
                f.message.setVisible(on and bool(f.message.text()))
                shown += on
            box.setVisible(shown > 0)

    # --- actions ------------------------------------------------------------------------------

    def apply(self) -> bool:
        """Ask for the scene to be rebuilt with the edited values; refused (False, the message
        next to the field) when the reader finds a problem."""
        if self.base is None:
            return False
        if self.check() is not None:
            return False
        self.summary.setStyleSheet("")
        self.summary.setText("rebuilding the scene ...")
        self.apply_requested.emit(self.values())
        return True

    def applied(self, data: dict) -> None:
        """The scene was rebuilt from ``data``: it is the new base."""
        self.base = copy.deepcopy(data)
        self.revert()
        self.summary.setText("applied: the scene was rebuilt")

    def apply_failed(self, message: str) -> None:
        """The rebuild failed (a problem the reader cannot see, e.g. a scene too large): the
        scene is unchanged."""
        self.summary.setStyleSheet(ERROR_STYLE)
        self.summary.setText(message.splitlines()[0] if message else "the rebuild failed")

    def save_as(self, path) -> Path:
        """Write the edited project as JSON (refused with the reader's message when invalid).
        Raises ChipSimError for an invalid project, OSError for a file that cannot be written."""
        data = self.values()
        self._parse(data)                      # ProjectError: shown by the caller
        from chipsim.io.atomic import atomic_write_text
        path = Path(path)
        atomic_write_text(path, json.dumps(data, indent=2) + "\n")
        self.saved.emit(str(path))
        return path

    def save_as_dialog(self) -> None:
        if self.base is None:
            return
        if self.check() is not None:
            return
        start = self.path or "project.json"
        path, _ = QFileDialog.getSaveFileName(self, "Save project as", start,
                                              "Project files (*.json)")
        if not path:
            return
        try:
            self.save_as(path)
        except (ChipSimError, OSError) as err:
            self.apply_failed(str(err))
            return
        self.summary.setStyleSheet("")
        self.summary.setText(f"saved {path}")
