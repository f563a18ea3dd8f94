"""The evaluation figure: per-task FGS and TPC bars with the failure reasons, as a PNG.

Drawn with OpenCV (no plotting library in the cell's dependencies). One row per task:
an FGS bar (with its bootstrap 95 % interval as a black line) and a TPC bar (0..100 %) and
the most frequent failure reasons.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import cv2
import numpy as np

ROW_PX, LABEL_PX, BAR_PX, WIDTH_PX = 64, 190, 300, 1100
FGS_COLOUR, TPC_COLOUR, TEXT_COLOUR = (60, 140, 40), (180, 110, 30), (20, 20, 20)


def draw_summary(summary: Mapping[str, dict], title: str) -> np.ndarray:
    """BGR image of the per-task summary (:func:`~.closed_loop.summarise`)."""
    height = 50 + ROW_PX * max(1, len(summary))
    image = np.full((height, WIDTH_PX, 3), 255, np.uint8)
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(image, title[:110], (10, 28), font, 0.55, TEXT_COLOUR, 1, cv2.LINE_AA)
    for row, (task, entry) in enumerate(summary.items()):
        top = 45 + row * ROW_PX
        cv2.putText(image, f"{task} ({entry['trials']})", (10, top + 30), font, 0.5, TEXT_COLOUR, 1,
                    cv2.LINE_AA)
        bars = (("FGS", entry["fgs_percent"], FGS_COLOUR),
                ("TPC", entry["tpc_percent"], TPC_COLOUR))
        for index, (name, value, colour) in enumerate(bars):
            y = top + 8 + index * 24
            cv2.rectangle(image, (LABEL_PX, y), (LABEL_PX + BAR_PX, y + 18), (225, 225, 225), -1)
            cv2.rectangle(image, (LABEL_PX, y), (LABEL_PX + int(BAR_PX * value / 100.0), y + 18),
                          colour, -1)
            cv2.putText(image, f"{name} {value:.0f}%", (LABEL_PX + BAR_PX + 8, y + 14), font, 0.45,
                        TEXT_COLOUR, 1, cv2.LINE_AA)
            if name == "FGS" and "fgs_interval" in entry:
                low, high = (LABEL_PX + int(BAR_PX * bound / 100.0) for bound in entry["fgs_interval"])
                cv2.line(image, (low, y + 9), (high, y + 9), TEXT_COLOUR, 2)
        reasons = sorted(entry["failures"].items(), key=lambda item: -item[1])[:2]
        for index, (reason, count) in enumerate(reasons):
            cv2.putText(image, f"{count}x {reason}"[:70],
                        (LABEL_PX + BAR_PX + 110, top + 22 + 22 * index),
                        font, 0.4, (40, 40, 160), 1, cv2.LINE_AA)
    return image


def write_summary_png(summary: Mapping[str, dict], title: str, path: str | Path) -> None:
    """Write :func:`draw_summary` to ``path`` (PNG)."""
    if not cv2.imwrite(str(path), draw_summary(summary, title)):
        raise OSError(f"cannot write the figure {path}")
