"""Annotated preview: glove mask overlay, track marker, raw direction and command."""

from __future__ import annotations

import cv2
import numpy as np

from fogpilot.services.gesture.types import FrameResult, Image

_ARROW = {"up": (0, -1), "down": (0, 1), "left": (-1, 0), "right": (1, 0)}


def annotate(frame: Image, result: FrameResult, command: str) -> Image:
    """A copy of ``frame`` (BGR) with the detection drawn on it."""
    out = frame.copy()
    if result.mask is not None:
        h, w = out.shape[:2]
        mask = result.mask
        if mask.shape[:2] != (h, w):
            mask = cv2.resize(mask, (w, h), interpolation=cv2.INTER_NEAREST)
        tint = out.copy()
        tint[mask > 0] = (0, 255, 255)
        out = cv2.addWeighted(out, 0.65, tint, 0.35, 0.0)
    if result.found:
        c = (int(result.x), int(result.y))
        r = max(6, int(np.sqrt(max(result.area, 1.0)) * 0.6))
        colour = (0, 165, 255) if result.ambiguous else (0, 255, 0)
        cv2.circle(out, c, r, colour, 2)
        if result.raw in _ARROW:
            dx, dy = _ARROW[result.raw]
            cv2.arrowedLine(out, c, (c[0] + dx * 2 * r, c[1] + dy * 2 * r), (0, 0, 255), 3)
    text = f"raw {result.raw:<5}  cmd {command or '-'}"
    cv2.putText(out, text, (10, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (0, 0, 0), 4)
    cv2.putText(out, text, (10, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2)
    return out
