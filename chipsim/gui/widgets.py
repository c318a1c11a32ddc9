"""Small widget helpers shared by the main window and the parameter panel."""

from __future__ import annotations

from PySide6.QtWidgets import QCheckBox, QPushButton


def button(text: str, slot, tip: str = "") -> QPushButton:
    """A push button that calls ``slot`` when clicked, with the tool tip ``tip``."""
    b = QPushButton(text)
    if tip:
        b.setToolTip(tip)
    b.clicked.connect(slot)
    return b


def check_box(text: str, slot, checked: bool = False, tip: str = "") -> QCheckBox:
    """A check box, ``checked`` at the start (before ``slot`` is connected: the start value
    calls nothing), that calls ``slot(on)`` when toggled, with the tool tip ``tip``."""
    b = QCheckBox(text)
    if checked:
        b.setChecked(True)
    if tip:
        b.setToolTip(tip)
    b.toggled.connect(slot)
    return b
