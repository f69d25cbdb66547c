"""Shared drawing helpers for the worlds' ``rgb_array`` renders (PIL): grids, letters, captions."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from functools import lru_cache
from typing import Any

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
def font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """A font of about ``size`` pixels (PIL's bundled font; scalable where FreeType exists)."""
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow < 10.1 has no sized default font; no FreeType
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


# ---------------------------------------------------------------------- ZoneEnv's pictures
_ZONE_FALLBACK_RGB = ((31, 119, 180), (44, 160, 44), (214, 39, 40), (148, 103, 189),
                 (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207))
_ZONE_NAMED_RGB = {"blue": (40, 90, 230), "green": (40, 170, 60), "yellow": (240, 200, 20),
              "magenta": (210, 40, 200), "red": (220, 40, 40), "cyan": (20, 190, 210),
              "orange": (250, 140, 20), "purple": (120, 50, 180), "black": (30, 30, 30),
              "white": (250, 250, 250), "grey": (128, 128, 128), "gray": (128, 128, 128)}
_ARROWS = ">^<v"
#: caption lines under a ZoneEnv picture with a task, so that every frame has the same size
ZONE_CAPTION_LINES = 3


def colour_rgb(name: str, index: int) -> tuple[int, int, int]:
    """An RGB triple for a colour name (known names, else PIL's colour table, else a palette)."""
    if name.lower() in _ZONE_NAMED_RGB:
        return _ZONE_NAMED_RGB[name.lower()]
    try:
        from PIL import ImageColor

        return ImageColor.getrgb(name)[:3]
    except (ImportError, ValueError):
        return _ZONE_FALLBACK_RGB[index % len(_ZONE_FALLBACK_RGB)]


def _caption_lines(draw: Any, font: Any, text: str, width: int) -> list[str]:
    """Greedy word-wrap of the caption to the picture width (long tokens are cut)."""
    lines: list[str] = []
    current = ""
    for word in text.split():
        trial = f"{current} {word}" if current else word
        if draw.textlength(trial, font=font) <= width or not current:
            current = trial
        else:
            lines.append(current)
            current = word
        while draw.textlength(current, font=font) > width and len(current) > 1:
            cut = len(current) - 1
            while cut > 1 and draw.textlength(current[:cut], font=font) > width:
                cut -= 1
            lines.append(current[:cut])
            current = current[cut:]
    if current:
        lines.append(current)
    return lines or [""]


def zone_rgb(env: Any) -> np.ndarray:
    """Top-down RGB picture: walls, zone disks, the robot with a heading line, caption below."""
    size = env.render_size
    face = font(max(10, size // 26))
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    status = f"t={env.steps}  in: {', '.join(sorted(env.events())) or '-'}"
    # Without a caption only the status line is drawn; with one (TaskableEnv.render sets it to the
    # task), always ZONE_CAPTION_LINES lines, so that every frame has the same size.
    lines = _caption_lines(probe, face, f"task: {env.caption}", size - 12) if env.caption else []
    if len(lines) > ZONE_CAPTION_LINES:
        lines = lines[:ZONE_CAPTION_LINES]
        lines[-1] = lines[-1][: max(1, len(lines[-1]) - 2)] + " …"
    line_h = int(face.size * 1.25) if hasattr(face, "size") else 12
    caption_h = line_h * ((ZONE_CAPTION_LINES if env.caption else 0) + 1) + 10
    image = Image.new("RGB", (size, size + caption_h), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    scale = size / (2.0 * env.half_size)

    def px(x: float, y: float) -> tuple[float, float]:
        return (x + env.half_size) * scale, (env.half_size - y) * scale

    draw.rectangle(
        [0, 0, size - 1, size - 1],
        fill=(236, 236, 230),
        outline=(60, 60, 60),
        width=max(2, size // 96),
    )
    grid = max(1, int(env.half_size))
    for g in range(-grid, grid + 1):  # 1 m grid lines
        gx, _ = px(g, 0)
        _, gy = px(0, g)
        draw.line([gx, 0, gx, size], fill=(222, 222, 214))
        draw.line([0, gy, size, gy], fill=(222, 222, 214))
    zr = env.zone_radius * scale
    for x, y, c in env._zones:
        cx, cy = px(x, y)
        rgb = colour_rgb(env.propositions[c], c)
        draw.ellipse(
            [cx - zr, cy - zr, cx + zr, cy + zr],
            fill=rgb,
            outline=tuple(v // 2 for v in rgb),
            width=2,
        )
    rx, ry, heading = env.robot_pose
    cx, cy = px(rx, ry)
    rr = max(3.0, env.robot_radius * scale)
    draw.ellipse(
        [cx - rr, cy - rr, cx + rr, cy + rr], fill=(230, 60, 30), outline=(20, 20, 20), width=2
    )
    tip = (cx + 2.2 * rr * math.cos(heading), cy - 2.2 * rr * math.sin(heading))
    draw.line([cx, cy, tip[0], tip[1]], fill=(20, 20, 20), width=max(2, size // 128))
    y0 = size + 5
    for i, line in enumerate(lines):
        draw.text((6, y0 + i * line_h), line, fill=(0, 0, 0), font=face)
    draw.text((6, y0 + len(lines) * line_h), status, fill=(90, 90, 90), font=face)
    return np.asarray(image, dtype=np.uint8)




def zone_ansi(env: Any, cols: int = 41, rows: int = 21) -> str:
    """A character map: '#' walls, zone cells by colour initial, the robot as an arrow, caption."""
    initials: dict[int, str] = {}
    for i, name in enumerate(env.propositions):
        letter = name[0].lower()
        initials[i] = letter if letter not in initials.values() else str(i % 10)
    h = env.half_size
    rx, ry, heading = env.robot_pose
    robot_cell = (
        min(cols - 1, int((rx + h) / (2 * h) * cols)),
        min(rows - 1, int((h - ry) / (2 * h) * rows)),
    )
    arrow = _ARROWS[int(((heading + math.pi / 4) % (2 * math.pi)) // (math.pi / 2))]
    r2 = env.zone_radius ** 2
    out = ["#" * (cols + 2)]
    for j in range(rows):
        y = h - (j + 0.5) * 2 * h / rows
        row = []
        for i in range(cols):
            x = -h + (i + 0.5) * 2 * h / cols
            ch = "."
            for zx, zy, c in env._zones:
                if (x - zx) ** 2 + (y - zy) ** 2 <= r2:
                    ch = initials[c]
            row.append(arrow if (i, j) == robot_cell else ch)
        out.append("#" + "".join(row) + "#")
    out.append("#" * (cols + 2))
    legend = "  ".join(f"{initials[i]}={name}" for i, name in enumerate(env.propositions))
    out.append(f"{legend}  {arrow}=robot")
    if env.caption:
        out.append(f"task: {env.caption}")
    out.append(f"t={env.steps}  in: {', '.join(sorted(env.events())) or '-'}")
    return "\n".join(out) + "\n"
