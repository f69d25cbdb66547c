"""Shared drawing helpers for the worlds' ``rgb_array`` renders (PIL): grids, letters, captions."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

RGB = tuple[int, int, int]

WHITE: RGB = (255, 255, 255)
BLACK: RGB = (0, 0, 0)
GREY: RGB = (128, 128, 128)
LIGHT: RGB = (235, 235, 235)
WALL: RGB = (70, 70, 70)
AGENT: RGB = (220, 60, 40)
COLOURS: dict[str, RGB] = {
    "red": (220, 50, 50),
    "green": (40, 170, 60),
    "blue": (50, 90, 220),
    "yellow": (230, 200, 40),
    "white": (250, 250, 250),
    "black": (20, 20, 20),
    "magenta": (200, 60, 200),
    "cyan": (40, 190, 200),
}


@lru_cache(maxsize=8)
def font(size: int) -> ImageFont.ImageFont:
    """A font of about ``size`` pixels (PIL's bundled font; scalable where FreeType exists)."""
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has no sized default font
        return ImageFont.load_default()


def draw_centered_text(draw: ImageDraw.ImageDraw, box: Sequence[float], text: str, size: int,
                       fill: RGB = BLACK) -> None:
    """Write ``text`` centred in the ``(x0, y0, x1, y1)`` box."""
    f = font(size)
    x0, y0, x1, y1 = box
    left, top, right, bottom = draw.textbbox((0, 0), text, font=f)
    x = (x0 + x1 - (right - left)) / 2 - left
    y = (y0 + y1 - (bottom - top)) / 2 - top
    draw.text((x, y), text, fill=fill, font=f)


def grid_canvas(rows: int, cols: int, cell: int) -> tuple[Image.Image, ImageDraw.ImageDraw]:
    """A white image with grid lines for a ``rows x cols`` board of ``cell``-pixel squares."""
    img = Image.new("RGB", (cols * cell + 1, rows * cell + 1), WHITE)
    draw = ImageDraw.Draw(img)
    for r in range(rows + 1):
        draw.line([(0, r * cell), (cols * cell, r * cell)], fill=GREY)
    for c in range(cols + 1):
        draw.line([(c * cell, 0), (c * cell, rows * cell)], fill=GREY)
    return img, draw


def fill_cell(draw: ImageDraw.ImageDraw, row: int, col: int, cell: int, colour: RGB) -> None:
    """Paint one square of the board."""
    draw.rectangle(
        [col * cell + 1, row * cell + 1, (col + 1) * cell - 1, (row + 1) * cell - 1], fill=colour
    )


def letter_cell(draw: ImageDraw.ImageDraw, row: int, col: int, cell: int, text: str,
                fill: RGB = BLACK) -> None:
    """Write a letter in one square."""
    draw_centered_text(draw, (col * cell, row * cell, (col + 1) * cell, (row + 1) * cell), text,
                       int(cell * 0.6), fill)


def agent_marker(
    draw: ImageDraw.ImageDraw, row: int, col: int, cell: int, colour: RGB = AGENT
) -> None:
    """Draw the agent as a ring around its square (so a letter beneath stays readable)."""
    pad = max(2, cell // 10)
    draw.ellipse(
        [col * cell + pad, row * cell + pad, (col + 1) * cell - pad, (row + 1) * cell - pad],
        outline=colour,
        width=max(2, cell // 12),
    )


def add_caption(frame: np.ndarray, text: str, size: int = 14, lines: int = 3) -> np.ndarray:
    """Append a white band with ``text`` under ``frame``: wrapped to the frame's width and cut to
    ``lines`` lines, so that every frame of an episode has the same size (as GIFs need)."""
    height, width = frame.shape[:2]
    chars = max(10, int(width / (size * 0.55)))
    wrapped = textwrap.wrap(text, chars) or [""]
    if len(wrapped) > lines:
        wrapped = wrapped[:lines]
        wrapped[-1] = wrapped[-1][: max(1, chars - 4)] + " ..."
    band = (size + 4) * lines + 6
    img = Image.new("RGB", (width, height + band), WHITE)
    img.paste(Image.fromarray(np.ascontiguousarray(frame[..., :3]).astype(np.uint8)), (0, 0))
    draw = ImageDraw.Draw(img)
    for i, line in enumerate(wrapped):
        draw.text((4, height + 3 + i * (size + 4)), line, fill=BLACK, font=font(size))
    return np.asarray(img, dtype=np.uint8)


def to_array(img: Image.Image) -> np.ndarray:
    """A PIL image as an ``(H, W, 3) uint8`` array."""
    return np.asarray(img.convert("RGB"), dtype=np.uint8)
