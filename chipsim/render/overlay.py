"""Legend and info text drawn with a QPainter over a rendered frame (widget or offscreen image).

The colour bar is painted row by row from the colour map's lookup table (no scaling, so its
pixels are exactly the map's colours after luma correction): the top row is ``vmax``, the
bottom row ``vmin``. Materials get swatches in the palette colours, a constant field one swatch
(the map's middle colour) and one value. Legend and info text sit on a translucent black
backdrop (``BACKDROP``), so they read over bright particles.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPoint, QRect, Qt
from PySide6.QtGui import QColor, QFont, QImage, QPainter

from chipsim.render import colormap as cm

BAR_WIDTH = 18
MARGIN = 14


def legend_bar_rect(width: int, height: int) -> QRect:
    """Where the colour bar goes in a ``width`` x ``height`` image (right edge, upper half)."""
    bar_h = max(int(0.42 * height), 40)
    return QRect(width - MARGIN - BAR_WIDTH, MARGIN + 22, BAR_WIDTH, bar_h)


def _fmt(v: float) -> str:
    return f"{v:.4g}"


#: the legend's and info text's backdrop: translucent black, so white text reads over bright
#: particles; the colour bar and swatches are painted over it, opaque (their exact colours)
BACKDROP = QColor(0, 0, 0, 185)
PAD = 6


def backdrop_rect(painter: QPainter, width: int, height: int, legend) -> QRect:
    """The rectangle behind the legend (title, bar or swatches, value labels)."""
    fm = painter.fontMetrics()
    unit = f" [{legend.unit}]" if legend.unit else ""
    right = width - MARGIN + PAD
    top = MARGIN - PAD
    if legend.kind == "category":
        widest = max(fm.horizontalAdvance(legend.title),
                     max((fm.horizontalAdvance(n) + 20 for n, _ in legend.categories),
                         default=0))
        bottom = MARGIN + 22 + 20 * len(legend.categories) - 4 + PAD
    elif legend.kind == "components":
        lines = _component_lines(legend, unit)
        widest = max(fm.horizontalAdvance(t) for t in [legend.title + unit] + lines)
        bottom = MARGIN + 20 + 16 * len(lines) + PAD
    elif legend.kind == "constant":
        bar = legend_bar_rect(width, height)
        label = _constant_label(legend, unit)
        widest = max(fm.horizontalAdvance(legend.title + unit),
                     fm.horizontalAdvance(label) + 6 + BAR_WIDTH)
        bottom = bar.top() + BAR_WIDTH + PAD
    else:
        bar = legend_bar_rect(width, height)
        values = (legend.vmax, 0.5 * (legend.vmin + legend.vmax), legend.vmin)
        widest = max([fm.horizontalAdvance(legend.title + unit)]
                     + [fm.horizontalAdvance(_fmt(v)) + 6 + BAR_WIDTH for v in values])
        bottom = bar.bottom() + 8 + PAD
    left = width - MARGIN - widest - PAD
    return QRect(left, top, right - left, bottom - top)


def _component_lines(legend, unit: str) -> list[str]:
    return ["x -> red, y -> green, z -> blue", f"|v| max {_fmt(legend.vmax)}{unit}"]


def _constant_label(legend, unit: str) -> str:
    return f"{_fmt(legend.vmin)} {legend.unit} everywhere".replace("  ", " ")


def draw_legend(painter: QPainter, width: int, height: int, legend, gamma: float = 1.0) -> None:
    """Paint ``legend`` (a :class:`~chipsim.render.scene.Legend`) at the right edge, on a
    translucent backdrop. A constant field ("constant") gets one swatch and one value."""
    painter.save()
    font = QFont()
    font.setPixelSize(12)
    painter.setFont(font)
    painter.setRenderHint(QPainter.RenderHint.Antialiasing, False)
    painter.fillRect(backdrop_rect(painter, width, height, legend), BACKDROP)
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
        for k, line in enumerate(_component_lines(legend, unit)):
            painter.drawText(QRect(0, MARGIN + 20 + 16 * k, width - MARGIN, 16),
                             int(Qt.AlignRight), line)
        painter.restore()
        return
    if legend.kind == "constant":
        c = cm.gamma_correct(cm.constant_color(legend.colormap)[None, :], gamma)[0]
        swatch = QRect(bar.left(), bar.top(), bar.width(), BAR_WIDTH)
        painter.fillRect(swatch, QColor(int(c[0]), int(c[1]), int(c[2])))
        painter.setPen(QColor(200, 200, 200))
        painter.drawRect(swatch.adjusted(-1, -1, 0, 0))
        painter.setPen(text)
        painter.drawText(QRect(0, swatch.top(), bar.left() - 6, swatch.height()),
                         int(Qt.AlignRight | Qt.AlignVCenter), _constant_label(legend, unit))
        painter.restore()
        return
    table = cm.gamma_correct(cm.lut(legend.colormap), gamma)
    h = bar.height()
    # the bar as one image, a row per lookup-table entry (one call instead of one per row)
    t = 1.0 - np.arange(h) / max(h - 1, 1)
    rows = table[np.round(t * (cm.LUT_SIZE - 1)).astype(np.int64)][:, :3].astype(np.uint8)
    pixels = np.ascontiguousarray(np.repeat(rows[:, None, :], bar.width(), axis=1))
    image = QImage(pixels.data, bar.width(), h, 3 * bar.width(), QImage.Format.Format_RGB888)
    painter.drawImage(bar.topLeft(), image)
    del image
    painter.setPen(QColor(200, 200, 200))
    painter.drawRect(bar.adjusted(-1, -1, 0, 0))
    painter.setPen(text)
    for t, value in ((1.0, legend.vmax), (0.5, 0.5 * (legend.vmin + legend.vmax)),
                     (0.0, legend.vmin)):
        y = bar.top() + int(round((1.0 - t) * (h - 1)))
        painter.drawText(QRect(0, y - 8, bar.left() - 6, 16),
                         int(Qt.AlignRight | Qt.AlignVCenter), _fmt(value))
    painter.restore()


def info_rect(painter: QPainter, width: int, height: int, lines: list[str]) -> QRect:
    """The rectangle behind the info text at the lower left."""
    fm = painter.fontMetrics()
    widest = max((fm.horizontalAdvance(t) for t in lines), default=0)
    top = height - MARGIN - 16 * len(lines)
    return QRect(MARGIN - PAD, top - PAD + 1, widest + 2 * PAD, 16 * len(lines) + 2 * PAD - 2)


def draw_info(painter: QPainter, width: int, height: int, lines: list[str]) -> None:
    """Info text (time, step, particles) at the lower left, on a translucent backdrop."""
    painter.save()
    font = QFont()
    font.setPixelSize(12)
    painter.setFont(font)
    painter.fillRect(info_rect(painter, width, height, lines), BACKDROP)
    painter.setPen(QColor(235, 235, 235))
    y = height - MARGIN - 16 * len(lines)
    for k, line in enumerate(lines):
        painter.drawText(QRect(MARGIN, y + 16 * k, width, 16), int(Qt.AlignLeft), line)
    painter.restore()


def info_lines(snapshot, data) -> list[str]:
    """The lower-left info text of a frame."""
    shown = f"{data.count:,} of {data.total:,}" if data.count != data.total else f"{data.total:,}"
    return [f"t = {snapshot.time:.6g} s   step {snapshot.step:,}   particles {shown}"]


class OverlayCache:
    """Legend and info text as small pre-painted images (raster engine), repainted only when
    what they show changes; a GL widget then draws two images per frame instead of a few
    hundred QPainter calls through the OpenGL paint engine (each of them a round trip for the
    interpreter lock while the worker thread steps: the GUI thread's long event gaps)."""

    def __init__(self):
        self._legend = (None, None)
        self._info = (None, None)

    @staticmethod
    def _paint(rect: QRect, dpr: float, draw) -> tuple[QPoint, QImage]:
        image = QImage(max(int(np.ceil(rect.width() * dpr)), 1),
                       max(int(np.ceil(rect.height() * dpr)), 1),
                       QImage.Format.Format_ARGB32_Premultiplied)
        image.setDevicePixelRatio(dpr)
        image.fill(Qt.GlobalColor.transparent)
        p = QPainter(image)
        p.translate(-rect.left(), -rect.top())
        draw(p)
        p.end()
        return rect.topLeft(), image

    @staticmethod
    def _rects(width, height, legend, lines) -> tuple[QRect | None, QRect]:
        scratch = QImage(1, 1, QImage.Format.Format_ARGB32_Premultiplied)
        p = QPainter(scratch)
        font = QFont()
        font.setPixelSize(12)
        p.setFont(font)
        legend_box = backdrop_rect(p, width, height, legend) if legend is not None else None
        info_box = info_rect(p, width, height, lines)
        p.end()
        return legend_box, info_box

    def images(self, width: int, height: int, legend, lines: list[str], gamma: float = 1.0,
               dpr: float = 1.0) -> list[tuple[QPoint, QImage]]:
        """(top left, image) pairs to draw over a ``width`` x ``height`` frame: the legend
        (``legend`` None: none) and the info ``lines``, as draw_legend and draw_info paint
        them."""
        key_l = (width, height, dpr, gamma, repr(legend)) if legend is not None else None
        key_i = (width, height, dpr, tuple(lines))
        if key_l != self._legend[0] or key_i != self._info[0]:
            legend_box, info_box = self._rects(width, height, legend, lines)
            if key_l != self._legend[0]:
                part = None if legend is None else self._paint(
                    legend_box, dpr, lambda p: draw_legend(p, width, height, legend, gamma))
                self._legend = (key_l, part)
            if key_i != self._info[0]:
                self._info = (key_i, self._paint(
                    info_box, dpr, lambda p: draw_info(p, width, height, lines)))
        return [part for part in (self._legend[1], self._info[1]) if part is not None]
