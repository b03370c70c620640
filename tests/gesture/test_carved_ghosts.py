"""A passing object's colour is no ghost (:mod:`fogpilot.services.gesture.carved_ghosts`):
the pixels a walker's colour was taken out of last frame are no ghost candidates, and
their count of unchanged frames starts again."""

from __future__ import annotations

import numpy as np

from fogpilot.services.gesture.background import Background
from fogpilot.services.gesture.carved_ghosts import carved_reach, on_mask, taken_out
from fogpilot.services.gesture.detector import RobustConfig

SHAPE = (60, 80)


def _box_mask(box: tuple[int, int, int, int]) -> np.ndarray:
    m = np.zeros(SHAPE, np.uint8)
    x0, y0, x1, y1 = box
    m[y0:y1, x0:x1] = 255
    return m


def test_taken_out_is_what_the_carving_removed() -> None:
    out = taken_out(_box_mask((10, 10, 30, 30)), _box_mask((10, 10, 20, 30)))
    assert np.array_equal(out, _box_mask((20, 10, 30, 30)))


def test_the_reach_grows_the_carved_pixels_by_the_objects_motion() -> None:
    reach = carved_reach(_box_mask((20, 10, 30, 20)), 2)
    assert reach is not None
    on = reach > 0
    assert on[10:20, 20:30].all() and on[8, 18] and on[21, 31]  # it and 2 px around it
    assert not on[15, 17] and not on[5, 5]  # 3 px away, elsewhere
    assert carved_reach(None, 2) is None
    assert carved_reach(np.zeros(SHAPE, np.uint8), 2) is None  # nothing carved
    assert carved_reach(_box_mask((0, 0, 80, 60)), -1) is None  # off


def _ghost_frames(cut_until: int, frames: int) -> list[int]:
    """Ghost pixels learned per frame on a still, glove-coloured region that differs from
    the background, when it is "carved" (no ghost) in the frames before ``cut_until``."""
    cfg = RobustConfig(bg_ghost=10, bg_ghost_recent=0, bg_ghost_first=False)
    bg = Background(cfg)
    bg.ghost = np.zeros(SHAPE, np.uint8)
    region = _box_mask((30, 10, 60, 50))
    still = np.zeros(SHAPE, np.uint8)  # no motion
    free = np.full(SHAPE, 255, np.uint8)
    out = []
    for f in range(frames):
        no_ghost = region if f < cut_until else None
        ghosts = bg._ghosts(region, still, free, region, None, no_ghost)
        out.append(int(np.count_nonzero(ghosts)))
    return out


def test_carved_pixels_become_no_ghost_and_count_again_after() -> None:
    plain = _ghost_frames(cut_until=0, frames=12)
    assert plain.index(next(n for n in plain if n)) == 9  # a ghost after bg_ghost frames
    cut = _ghost_frames(cut_until=15, frames=30)
    assert not any(cut[:24])  # carved for 15 frames, then 10 more still frames needed
    assert cut[24] == 30 * 40  # the whole region, once it stood still uncarved for 10


def test_on_mask_reads_the_pixel_under_a_centre() -> None:
    m = _box_mask((20, 10, 30, 20))
    assert on_mask(m, 25.7, 15.2)
    assert not on_mask(m, 5.0, 5.0)
    assert not on_mask(m, -1.0, 15.0) and not on_mask(m, 80.0, 15.0)  # outside the image
    assert not on_mask(None, 25.0, 15.0)
