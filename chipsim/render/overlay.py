"""Legend and info text drawn with a QPainter over a rendered frame (widget or offscreen image).

The colour bar is painted row by row from the colour map's lookup table (no scaling, so its
pixels are exactly the map's colours after luma correction): the top row is ``vmax``, the
bottom row ``vmin``. Materials get swatches in the palette colours.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QRect, Qt
from PySide6.QtGui import QColor, QFont, QPainter

from chipsim.render import colormap as cm

BAR_WIDTH = 18
MARGIN = 14


def legend_bar_rect(width: int, height: int) -> QRect:
    """Where the colour bar goes in a ``width`` x ``height`` image (right edge, upper half)."""
    bar_h = max(int(0.42 * height), 40)
    return QRect(width - MARGIN - BAR_WIDTH, MARGIN + 22, BAR_WIDTH, bar_h)


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def draw_legend(painter: QPainter, width: int, height: int, legend, gamma: float = 1.0) -> None:
    """Paint ``legend`` (a :class:`~chipsim.render.scene.Legend`) at the right edge."""
    painter.save()
    font = QFont()
    font.setPixelSize(12)
    painter.setFont(font)
    text = QColor(235, 235, 235)
    unit = f" [{legend.unit}]" if legend.unit else ""
    if legend.kind == "category":
        y = MARGIN
        painter.setPen(text)
        painter.drawText(QRect(0, y, width - MARGIN, 16), int(Qt.AlignRight), legend.title)
        y += 22
        for name, rgb in legend.categories:
            c = cm.gamma_correct(np.array([rgb], np.uint8), gamma)[0]
            painter.fillRect(QRect(width - MARGIN - 14, y + 1, 14, 14),
                             QColor(int(c[0]), int(c[1]), int(c[2])))
            painter.setPen(text)
            painter.drawText(QRect(0, y, width - MARGIN - 20, 16), int(Qt.AlignRight), name)
            y += 20
        painter.restore()
        return
    bar = legend_bar_rect(width, height)
    painter.setPen(text)
    painter.drawText(QRect(0, MARGIN, width - MARGIN, 16), int(Qt.AlignRight),
                     legend.title + unit)
    if legend.kind == "components":
        lines = ["x -> red, y -> green, z -> blue", f"|v| max {_fmt(legend.vmax)}{unit}"]
        for k, line in enumerate(lines):
            painter.drawText(QRect(0, MARGIN + 20 + 16 * k, width - MARGIN, 16),
                             int(Qt.AlignRight), line)
        painter.restore()
        return
    table = cm.gamma_correct(cm.lut(legend.colormap), gamma)
    h = bar.height()
    for row in range(h):
        t = 1.0 - row / max(h - 1, 1)
        c = table[int(round(t * (cm.LUT_SIZE - 1)))]
        painter.fillRect(QRect(bar.left(), bar.top() + row, bar.width(), 1),
                         QColor(int(c[0]), int(c[1]), int(c[2])))
    painter.setPen(QColor(200, 200, 200))
    painter.drawRect(bar.adjusted(-1, -1, 0, 0))
    painter.setPen(text)
    for t, value in ((1.0, legend.vmax), (0.5, 0.5 * (legend.vmin + legend.vmax)),
                     (0.0, legend.vmin)):
        y = bar.top() + int(round((1.0 - t) * (h - 1)))
        painter.drawText(QRect(0, y - 8, bar.left() - 6, 16),
                         int(Qt.AlignRight | Qt.AlignVCenter), _fmt(value))
    painter.restore()


def draw_info(painter: QPainter, width: int, height: int, lines: list[str]) -> None:
    """Info text (time, step, particles) at the lower left."""
    painter.save()
    font = QFont()
    font.setPixelSize(12)
    painter.setFont(font)
    painter.setPen(QColor(235, 235, 235))
    y = height - MARGIN - 16 * len(lines)
    for k, line in enumerate(lines):
        painter.drawText(QRect(MARGIN, y + 16 * k, width, 16), int(Qt.AlignLeft), line)
    painter.restore()


def info_lines(snapshot, data) -> list[str]:
    """The lower-left info text of a frame."""
    shown = f"{data.count:,} of {data.total:,}" if data.count != data.total else f"{data.total:,}"
    return [f"t = {snapshot.time:.6g} s   step {snapshot.step:,}   particles {shown}"]
