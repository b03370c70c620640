"""Default ("robust") glove detector.

Per frame, at a reduced analysis resolution (``work_width`` px wide, coordinates mapped
back to the full frame):

1. segmentation (:mod:`.segment`): exposure gain, white balance, adaptive colour model,
   value and chroma floors, opening;
2. a motion cue (grey frame difference, or half the largest B, G, R one when that is
   more: a glove of its background's luminance; corrected for a global brightness
   change such as flicker, its threshold divided by the exposure gain in a dim scene,
   above the noise) and connected components, used to acquire a track (never a blob more
   than ``size_gate`` times the last settled hand's area: a passing person or car), to
   notice a still track that sits on a blue object while the hand moves, and to follow
   a glove merged with a still object;
3. one track (alpha-beta, constant velocity). Its measurement is a mean shift of a
   hand-sized window over the mask, started at the prediction, so the arm, a fragment of
   noise or a blue object touching the glove pulls the centre only as far as it reaches
   into that window. When the connected components under the window add up to much
   more than the hand's own area (a blue object merged with the glove), the track
   follows only the blue pixels that moved, in the same window; their direction is
   trusted when the rest of the merged mass is still (a book, a flag), otherwise the
   frame is ``ambiguous`` and reports no direction (emitting nothing beats emitting a
   wrong command). Before that, the glove is looked for by its own image
   (:mod:`.appearance`: its pixels kept while it stood on a blob of its own), which a
   blue walker or car passing behind it does not share; a distinct fit is followed
   (``look``), as is a proven glove whose blob grew past the hand by itself, joined by
   a still blue object not learned yet (``look_grown``; without a distinct fit it is
   dropped as a person entering). A track ambiguous for ``max_hold`` frames is dropped;
4. direction from the measured displacement over two frames relative to the hand size,
   with onset/release hysteresis (:mod:`.track`); an onset needs changed pixels in the
   glove's window (a blob changing shape moves its centre, not its pixels).

Background and identity (the glove among other blue things):

* a background model (:mod:`.background`), learned only where the image
  matches it and never under a confirmed track (nor over the glove-coloured regions it
  touches, within ``freeze_reach``: the rest of a hand tracked by a fragment): a pixel
  that has matched it for ``bg_static`` frames is no glove, so a still blue object drops
  out of the mask and a glove touching or crossing it stays a blob of its own;
* a blob that grows into pixels that were no blob (a hand entering the view) is adopted;
  only absorbing another blob of the previous frame is a merge;
* the remembered hand size is the identity: only a track that made a stroke
  (``prove_frames`` frames of one direction) teaches it (any settled track only keeps a
  blob ``size_gate`` times its size from being acquired); a track acquired while a hand
  is remembered teaches it only within ``teach_band`` of it, gives no direction outside
  ``size_floor`` to ``size_confirm`` times it, and once it has been ``alien_size`` times
  it for ``alien_frames`` frames it is "not the hand" for good (a walker acquired after a
  loss);
* a stroke's onset needs the glove to stand alone (little glove-coloured foreground
  around it: not a fragment in a cloud of noise or a ghost) and a speed above the
  measured jitter of its centre (a dim scene's speckled mask);
* passers-by (:mod:`.objects`: every blob is followed, cheaply): a blob that has moved
  steadily for longer than a stroke lasts is never acquired and a track alone on one is
  dropped; a blob that came in through the border or off a moving one and has not
  stood still since is "suspect": acquired only when nothing else moves, challenged by
  any other moving blob, and no onset on it (a hand rests between its strokes, a person
  or car walking past does not); no onset either while the glove's blob touches the
  border, and a direction held for longer than ``stroke_max`` frames makes the track
  "not the hand" for good; a proven track that grows to ``alien_size`` times its size
  at its stroke (a walker merging in slowly) likewise, and it teaches no size past
  ``teach_band`` times it. The one exception, a hand raised back into view: an inward
  stroke (away from the border its blob touched) of an object in through the border
  is held back and reported as the track's own speed falls below the onset speed
  within a stroke's time (a walker does not slow down), wholly in view, alone and the
  remembered hand's size (``reentry``), or not at all when that comes too late to land
  inside the stroke's 0.5 s grace; the fingertips of such a hand come in as separate
  blobs that join, which is the hand filling out, not a merge (``enter_grow``);
* only a track never ambiguous teaches the seen size (``seen_clean``): a ghost or a
  fragment followed between ambiguous frames taught a tenth of the hand's area;
* a stroke's onset needs the glove to have moved, not its mask: the blob's two edges
  across the stroke moved with its centre (``onset_translate``; a blob that only grows
  or shrinks, a resting glove fading into the background at one side and filling out
  again, moves its centre too), and the glove's pixels of ``baseline`` frames ago,
  shifted by the centre's displacement, match the frame now at least as well as
  unshifted (``onset_image``);
* with no proven hand in memory, directions need a track of the last settled size
  (``size_seen``: not a car's edge fragment a twentieth of it), and a track off the
  remembered hand's size gives way to a moving blob of the hand's size
  (``challenge_unsized``: a proven track left on a shrinking car fragment while the
  hand stroked away kept the hand from being re-acquired).

The proven hand raised back into view (:mod:`.returning`, ``hand_return``): a blob in
through the bottom border a moment ago, of the remembered proven hand's size, moving and
no passer, takes the track from one that never made a stroke; its stroke is judged by
the re-entry rules above, and while it stays that size it keeps the proven hand's size
remembered (``hand_return_refresh``: it is that hand, back in view); with no size
remembered any more, the last proven hand's size still tells it and is restored when it
is taken (``hand_return_last``: the glove did not change size while out of view).

Evidence of the hand (:mod:`.evidence`, ``evidence``): every followed object counts its
strokes (rest, a run carrying its whole box over 1.2 of its sizes, rest); a track whose
own object made none gives way at once to one that did lately (whatever its suspect
flag, and its size unless a proven hand is remembered).

With no proven hand remembered, a track that never made a stroke may also be challenged
by a moving blob down to ``challenge_bulky`` of its area (:mod:`.bulky`): the glove is a
fifth or a quarter of the book, flag or walker such a track sits on, and the plain
challenge band (0.3-3x the track) never let it take the track. A track on the proven
hand raised back into view gives way to no evidence of a stroke made before its own
object appeared (:mod:`.stale_evidence`, ``evidence_fresh``): that was the hand's, before
it left, and the object still there is what it left behind.

A blob several times the hand's area is searched for a passing object's one flat colour
(:mod:`.mover_colour`, ``mover_colour``): when the glove's template does not share it,
its pixels leave the mask, so a glove in front of a walker or car stays a blob of its own
(followed, acquired and judged as anywhere else), and a blob new where that was done is a
piece of the object (suspect, ``mover_pieces``), except the proven glove itself coming
out of the merge where its template followed it (``emerged_reach``, :mod:`.emerged`).
An onset also needs the track's blob to have been one object for ``onset_identity``
frames (the speckled pieces of a car the
background half learned are a new object every frame or two), the borders the blob
touches to be the same over the baseline (``onset_border_steady``: a blob coming off the
border changes which of its parts are seen), its centre measured one way over it, by its
blob or by the template (``onset_one_fit``), and no drift run just before it
(``onset_crept``: a turn restarts the run without a rest); :mod:`.left_view`.

The proven hand dropping out of view (:mod:`.leaving`, ``leave_report``): a "down" onset
of a track that came onto the bottom border within the baseline, its top edge going down
with its centre, is reported past the border guards (a cut never moves a centre outward
faster than its object), when it is the proven hand's size, not suspect, alone and its
image moved.

A stroke under way when the glove merges with a passer beside it goes on (:mod:`.carry`):
through the template's first fit when that continues the stroke (``look_carry``; it was
ended and the track disarmed there), and through up to ``merged_carry`` frames measured by
the merged blob's moving pixels (no distinct fit) whose centre continues it, for a proven
track of the remembered hand's size not on a suspect object (those frames were
ambiguous, and the debouncer lost the stroke begun a frame or two before).

A track's object suspect only for moving steadily since it appeared is not suspect for
the track when it appeared soon after the track last saw its object at rest
(:mod:`.reborn`, ``reborn_rest``): the resting glove's blob re-born as a new object as
it moves off (half learned into the spot it rested on, or in pieces), its stroke the
rest's continuation, not a walker's steady motion.

A ghost (a blue object covered by the arm or the hand while the background was learned,
then uncovered) is background once it has been glove-coloured, different from the
background and still for ``bg_ghost`` frames outside the tracked glove, where the
tracked glove was a moment ago (``bg_ghost_recent``: it moved off; :mod:`.ghosts`). The
pieces of a glove cut by such a learned spot, moving under the window it is acquired
with, are the track's own (:mod:`.fragments`): their joining is no merge.

Known limitation: a glove that rests, untracked, for ``bg_static`` frames (typically at
the start, before it ever moved) becomes background where it rested; moving off only
partly, its overlap with that spot stays invisible, the track measures a fragment and
the remembered hand size can lock onto it for ``forget_size`` frames (no direction from
the whole hand meanwhile).
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from fogpilot.schemas.messages import Gesture
from fogpilot.services.gesture.apart import apart_pixels
from fogpilot.services.gesture.appearance import (
    AppearanceConfig,
    GloveAppearance,
    moved_alone,
    shift_difference,
)
from fogpilot.services.gesture.background import Background, any_above
from fogpilot.services.gesture.blind_still import merged_with_still
from fogpilot.services.gesture.blur import blurred_stroke
from fogpilot.services.gesture.bulky import challenge_floor
from fogpilot.services.gesture.carry import continues
from fogpilot.services.gesture.challenge import challenged_for, keeps_track
from fogpilot.services.gesture.colour import ColourModel, GloveConfig
from fogpilot.services.gesture.drift import Drift, DriftConfig
from fogpilot.services.gesture.emerged import emerging_glove, is_emerged
from fogpilot.services.gesture.first_proof import (
    Known,
    came_back,
    may_prove,
    may_start_out,
    rested,
    saw_still,
    went_out,
)
from fogpilot.services.gesture.fragments import labels_in, moving_pieces
from fogpilot.services.gesture.idle import went_nowhere
from fogpilot.services.gesture.leaving import came_onto_bottom, top_edge_moved
from fogpilot.services.gesture.left_view import one_fit, same_borders, still_crept
from fogpilot.services.gesture.mover_colour import MoverColourConfig, take_out
from fogpilot.services.gesture.moving_body import body_moving, on_moving_body
from fogpilot.services.gesture.objects import BlobView, Objects, ObjectsConfig, Thing
from fogpilot.services.gesture.reborn import rest_vouches
from fogpilot.services.gesture.returning import ReturnConfig, returning, still_the_hand
from fogpilot.services.gesture.segment import SegmentConfig, Segmenter, median_u8
from fogpilot.services.gesture.speck import outgrown
from fogpilot.services.gesture.stale_evidence import before_return
from fogpilot.services.gesture.suspects import ends_on_suspect, moved_along
from fogpilot.services.gesture.track import Track, TrackConfig
from fogpilot.services.gesture.types import FrameResult, Image, in_band

_DILATE = np.ones((3, 3), np.uint8)  # one px of slack around the frame difference


@dataclass(frozen=True)
class RobustConfig:
    """Detector tuning (tuned on synth seeds 0-99 only). Fractions are of the image area."""

    work_width: int = 320  # px of the analysis image
    min_area_frac: float = 0.0005  # smallest blob considered (~38 px^2 at 320x240)
    max_area_frac: float = 0.12  # a blob bigger than this cannot be a hand alone
    window: float = 0.8  # half-side of the measurement window, hand sizes (sqrt area)
    grow: float = 2.0  # blob area / track area above which the glove is "merged"
    min_fill: float = 0.3  # window mask area / track area below which the glove is lost
    motion_thr: int = 14  # grey levels of frame difference counted as motion, at least
    motion_exposure: bool = True  # ... divided by the exposure gain (a dim scene) ...
    motion_noise: float = 3.0  # ... but then at least this many times the median difference
    learn_every: int = 3  # frames between colour-model updates from the tracked glove
    size_gate: float = 3.0  # acquire no blob > this x the last confirmed hand area (0: off)
    size_confirm: float = 2.0  # no direction from a track > this x the hand (0: off)
    alien_size: float = 3.0  # track / remembered hand area that, held, makes it "not the hand"
    alien_frames: int = 5  # frames in a row above alien_size that make a track "not the hand"
    teach_band: tuple[float, float] = (0.4, 2.0)  # track / hand area that updates the hand
    prove_frames: int = 3  # frames of one direction in a row that prove a track a hand
    freeze_reach: float = 1.5  # glove-coloured px this many track sizes out are not learned
    # Freeze box (idle tracks, :mod:`.idle`): an unproven track whose centre stayed
    # within this many track sizes of one spot for the last second is not frozen, as a
    # still one is not (0: off): a speckled flag's track jitters but goes nowhere, and its
    # freeze kept the flag from ever being learned (seed 1201 clip 9: the track on it
    # from frame 6 to the end). Measured (--jobs 1) 0 -> 0.6: mixed tuning sets 1200,
    # 1201, 1220, 1221 (36 clips) 96 -> 102 of 295 strokes, wrong commands 5 -> 2 (1200
    # clips 5 and 10, 1221 clip 3 lost theirs; none new); seed 600, 151000, 157000 (84
    # clips, all conditions) identical pooled (199/213, 209/218, 206/219, 0 wrong); only
    # the stretch case moved: 157000 clip 27 (sky) 7 -> 6 of 8. Seeds 1222/1223
    # (still_distractors, dim, leave; 18 clips) 135 -> 138 of 147, 0 wrong. Reach 0.45:
    # mixed 97 of 295 and 4 wrong (none new); 0.8: 103 and 3 wrong, one new (1201
    # clip 11, a track on a fragment while the re-entering glove stroked up).
    freeze_idle: float = 0.6
    extent_every: int = 4  # frames between two labellings of those surroundings
    size_floor: float = 0.4  # ... nor from one < this x the hand (a fragment, a ghost)
    forget_size: int = 90  # frames without a confirmed track before the hand size is forgotten
    seen_clean: bool = True  # only a track never ambiguous teaches ``seen_area``
    flicker_comp: bool = True  # motion: bring the previous frame to the current brightness
    merged_follow: bool = True  # a glove merged with a still object: follow its moving pixels
    merged_min: float = 0.15  # moving mask area / track area needed to follow a merged glove
    merged_still: float = 0.02  # moving fraction of a merged object's rest: still below it
    merged_age: int = 60  # frames a still object's pixels have been blue (0: not used)
    merged_old: float = 0.6  # fraction of the merged rest that must be that old
    merged_max_frac: float = 0.3  # merged mass above this image fraction is never "still"
    drop_big: bool = True  # drop a track that grew beyond ``max_area_frac`` (not a hand)
    max_hold: int = 15  # consecutive ambiguous frames after which the track drops (0: never)
    onset_motion: float = 0.1  # changed px in the glove's window / its area for an onset
    onset_clutter: float = 0.8  # mask px around the glove / its area above which no onset
    clutter_reach: float = 2.0  # half-side of that surrounding square, hand sizes
    background: bool = True  # track only glove-coloured pixels that differ from the background
    bg_rate: float = 0.02  # background learning rate per frame (time constant ~1.7 s)
    bg_thr: float = 18.0  # grey levels (max over B, G, R) of foreground, at least
    bg_noise: float = 3.0  # ... and this many times the median difference (noise, shimmer)
    # Two rules for a blue car covering most of the view (which lifts the median
    # difference and the whole-frame gain, so a glove on the car drops out): the noise
    # from a lower quantile (``bg_noise_q`` < 0.5) and the gain from last frame's matching
    # pixels only (``bg_gain_matched``, since removed: docs/gesture-experiments.md).
    # Both off: on the lead's unseen seeds 101000/107000/113000 they cost 14 strokes
    # (a dim clip 5 -> 0 of 8, a still-distractors clip 7 -> 2) and removed 1 wrong
    # command; on fresh seeds 119000/127000 (56 clips) recall with both on 369/423 and 1
    # wrong, both off 373/423 and 0 wrong.
    bg_noise_q: float = 0.5  # ... estimated from this quantile (0.5: the plain median)
    # The comparison's brightness gain from the pixels that are not glove-coloured, only
    # when it leaves their median difference lower than the whole frame's gain does
    # (:mod:`.bg_gain`; only when the noise lifts the threshold and glove-coloured pixels
    # cover a tenth of the view). A blue walker or car over a third of the
    # view made every still pixel differ by ~30 levels and the glove match its background
    # (tuning seed 1240 clip 10: 2 of 9 strokes). Measured (--jobs 1), off -> on:
    # mov1240 86 -> 90 of 114 strokes, wrong commands 1 -> 0 (clip 0); mix1200 49 -> 63 of
    # 115, mix1201 34 -> 33 of 114; all600 199 -> 199 of 213, c151000 210 -> 211 of 218,
    # c157000 203 -> 204 of 219, 0 wrong commands on all five. Taking any improvement
    # (no ``bg_gain._BIAS_GAP``): mov1240 94, mix1200 56, mix1201 33, but c151000 208 and
    # a wrong command on c157000 clip 12.
    bg_clear_gain: bool = True
    # ... and then the noise from the clear pixels when the whole frame's median is
    # ``background._CLEAR_GAP`` times theirs: the still scene is quiet at its own gain, so
    # a median many times that is a blue object's own difference (a walker over half the
    # view: medians 50-65 against 2-3, the glove 60-170 levels off, seed 1240 clips 5 and
    # 10). Measured (--jobs 1, with bg_clear_gain), off -> on: mov1240 90 -> 100 of 114,
    # mix1200 63 -> 62 of 115, mix1201 33 -> 36 of 114, all600 199 -> 201 of 213, c151000
    # 211 -> 211 of 218, c157000 204 -> 208 of 219; 0 wrong commands on all six.
    # (the removed bg_clear_stats, the clear pixels' gain and noise taken without these
    # gaps: mov1240 100 but a wrong command on clip 9, mix1200 55, mix1201 31.) Both rules against
    # neither on fresh tuning seeds, generated after the choice: 2311 (moving) 80 -> 108
    # of 118, wrong 1 -> 0; 2310 (mixed) 61 -> 55 of 114, wrong 3 -> 0 (gain rule alone
    # 58): the lower threshold lets a big blue blob merge with the glove and mover_colour
    # carves the glove out with it (2310 clip 2: 7 -> 4).
    bg_clear_gain_noise: bool = True
    bg_static: int = 20  # frames a pixel must have matched the background to be background
    # ... counted with a lone miss halving the count, not clearing it (:mod:`.steady`)
    bg_leak: bool = True
    bg_replace: int = 90  # frames a pixel must differ before its background is replaced
    bg_replace_unknown: int = 0  # ... while it is not known yet (what covered it at the start)
    # Glove-coloured, different from its background and still (no frame-to-frame change
    # above the noise-aware motion threshold) for this many frames in a row outside the
    # glove: a blue object uncovered, known background at once (0: off). See ``_ghosts``.
    # Measured on tuning seeds 700/701 still_distractors recall 86.3 -> 94.1 %, 0 wrong
    # commands there, on dim seeds 501/702 and on seed 703 (leave, moving, mixed), but on
    # seed 710 a `clean` clip whose glove rested at the start lost 4 of 8 strokes (its
    # pieces joining read as a merge: ``acquire_fragments`` fixed it) and on seed 600 a
    # clean clip lost 1 (its untracked resting rim learned: ``bg_ghost_recent`` fixed it).
    # On with both: seeds 920-924 (40 clips) 22 -> 12 strokes missed of 336, seed 600
    # (28 clips, all conditions) identical clip by clip, 0 wrong commands anywhere.
    bg_ghost: int = 10
    bg_ghost_core: bool = True  # ... and only the glove's own window shields unknown pixels
    bg_ghost_colour: bool = True  # ... only glove-coloured pixels (not an arm at rest)
    bg_ghost_first: bool = True  # ... only where the background is still the first frame's
    bg_ghost_objects: bool = True  # ... only on objects (objects.py) that stood still
    bg_ghost_until: int = 120  # ... only in the first frames (bg_replace + bg_static + 10)
    # ... only where the tracked glove was (its freeze box) in the last this many frames
    # (0: anywhere; :mod:`.ghosts`): the glove moved off it
    bg_ghost_recent: int = 30
    # A hand-sized object in through the border whose inward stroke ends: its stroke,
    # reported as it ends (``reentry_prompt``: from the track's own deceleration, not
    # once the object stood still, which came late: on fresh seed 97000 that report fell
    # outside the stroke's 0.5 s and was a wrong command).
    reentry: bool = True
    reentry_prompt: bool = True  # report at the deceleration (False: once it stood still)
    reentry_within: int = 30  # frames from the held-back onset to the stop (one stroke)
    reentry_band: tuple[float, float] = (0.5, 2.0)  # area / remembered hand area allowed
    reentry_frames: int = 3  # frames it is then reported (the debouncer confirms after 3)
    reentry_slow: int = 2  # frames in a row below the onset speed that end the stroke ...
    reentry_late: int = 4  # ... and after this many the report would come too late
    reentry_sides: bool = True  # inward from the border it came in through (else: nearest)
    # ... and not when the onset was held back because the track had been creeping
    # steadily (``onset_drift``): a walker coming in slowly, then faster, then slower
    reentry_drift: bool = True
    # ... and only when the track has gone that way over its last second (by a quarter
    # hand size, the major axis by ``dominance``): a centre that jumped in a merged
    # frame held back an "up" while the glove went right (.suspects)
    reentry_along: bool = True
    enter_grow: bool = True  # a fragment at the border filling out is the hand entering
    bg_wait: int = 0  # frames at the start without acquisition (background not known yet)
    onset_suspect: bool = True  # no onset on a suspect object until it stood still (objects)
    stroke_max: int = 30  # frames of one direction in a row beyond which it is no stroke
    onset_border: bool = True  # no onset while the glove's blob touches the image border
    # ... only a border across the stroke's axis (a left or right border for a left or
    # right stroke): a border cuts off the blob's centre across itself, not along it. A
    # glove raised to the top of the view, its fingertips cut off there, made its
    # left/right strokes with its blob touching the top (fast strokes blur it upwards)
    # and every onset was held back until the last frame (tuning seed 157000 clip 24,
    # ``fast``: 2 strokes). Only for a track of a proven hand's remembered size. False:
    # any border.
    onset_border_axis: bool = True
    passers: bool = True  # never track an object that moved steadily longer than a stroke
    teach_alone: bool = True  # only a glove standing alone teaches the hand's size
    suspect_weight: float = 0.1  # acquisition score factor of a suspect object (objects.py)
    challenge_suspect: bool = True  # a track on a suspect object gives way to a moving blob
    challenge_by_hand: bool = True  # an unproven still track is challenged by hand-sized blobs
    # A track off the remembered hand's size (a fragment of a passing car, left behind as
    # the hand stroked away) gives way to a moving blob of the hand's size, judged by it.
    challenge_unsized: bool = True
    # ... even a suspect track by a suspect blob ("one walker does not give way to
    # another" protects a track that could make a stroke, not one on a speck a twentieth
    # of the hand, which gives no direction anyway: a glove raised back into view, suspect
    # as anything in through the border, was kept from the one track by a flickering
    # speck of a still blue object for seconds; tuning seed 151000 clip 26). Measured:
    # 151000 + 157000 401 -> 402 of 437, 600 198 -> 199 of 213, seeds 980/981 mixed
    # 37 -> 37 of 98 and clouds 92 -> 92 of 99, 0 wrong commands (only mixed clips moved)
    challenge_speck_suspect: bool = True
    # Who may take the track from a still glove (:mod:`.challenge`): the frames of a
    # challenge count only while one followed object challenges (the pieces of a car
    # whose colour was taken out are a new object every frame), and a challenged track
    # whose own blob the acquisition then picks again goes on (not a fresh track that
    # forgot it was proven). Only for a glove at rest (``_resting_hand``). Measured
    # (--jobs 1): tuning seeds 1240-1243 (36 moving/still/dim clips) 273 -> 276 of 294,
    # 151000 + 157000 415 -> 416 of 437, 600 199 -> 199 of 213, mixed seeds 1200/1201
    # 38 -> 38 of 99 and 22 -> 22 of 97; wrong commands unchanged clip by clip (1 on seed
    # 1240 clip 0, 2 on 1200, none elsewhere); only three moving-distractor clips moved,
    # all up. For every track (not only a resting hand) mix1201 lost 6 strokes and made
    # a wrong command.
    challenge_same: bool = True
    challenge_keep: bool = True
    # A track that never made a stroke, with no proven hand remembered, may be challenged
    # by a moving blob down to this fraction of its area (not 0.3; 0: off): the glove
    # beside the book it rested on, the walker or the flag the track sits on (.bulky).
    # Measured (--jobs 1, session 12, with ``evidence_fresh``): ten mixed tuning sets
    # (mix1200/1201, m2100-m2103, mix2310, mix3731, mix4010/4011; 140 clips) 532 -> 541
    # of 1136 strokes (this flag alone 540), wrong commands unchanged clip by clip (4 on
    # m2100 clip 4, 3 on mix3731 clip 2); all600 201 -> 200, all4000 204 -> 203,
    # all4001, c151000, c157000 unchanged, six moving-distractor sets 618 -> 619 (mov2321
    # +1), no new wrong command anywhere. Fresh mixed tuning seeds 5300 and 5301 (28
    # clips, made after the rule): 85 -> 84 of 225 (5300 38 -> 37, 5301 47 -> 47: one
    # clip +1, one -1), wrong commands 5 -> 3 (5300 clips 10 and 11 lost theirs; 5300
    # clip 4 and 5301 clip 10's two remain).
    challenge_bulky: float = 0.1
    # With no proven hand in memory, directions need a track of the last settled size
    # (``seen_area``): a car's edge fragment a twentieth of it is no hand.
    size_seen: bool = True
    # An onset needs the glove's blob to have moved as a whole (both edges across the
    # stroke by this fraction of its centre's shift; 0: off): a blob that only grows or
    # shrinks moves its centre too (a resting glove fading into the background and
    # filling out again, a fragment of a passing car joining it).
    onset_translate: float = 0.25
    # An onset needs the image to agree: the glove's pixels of ``baseline`` frames ago,
    # moved by its centre's shift, must match the frame now better than left in place
    # (their mean colour difference at most this fraction of the unmoved one; 0: off).
    # A mask whose centre drifts while the glove rests (fading into the background at
    # one side, filling out at the other) has the image unmoved.
    onset_image: float = 1.0
    # Colour motion: a pixel moved when any of B, G, R changed by the motion threshold,
    # not only its grey level. A blue glove over an orange or brown background can have
    # the background's luminance (white balance swings bring them there and back): its
    # grey frame difference vanishes, a stroke "moves" no pixel and the glove is never
    # acquired nor its onset accepted (tuning seed 801 clip_006: a stroke with the hand
    # plainly in the mask and no pixel "moving"). Off: the grey difference alone.
    motion_colour: bool = True
    # ... a channel's difference counted at this weight (per-channel noise, codec chroma
    # noise, is larger than the grey level's, an average of three; a glove's colour edge
    # on a background of its luminance is still tens of grey levels in B or R)
    motion_colour_weight: float = 0.5
    # Fragments of one glove (:mod:`.fragments`): the moving components under the
    # acquisition window are the new track's own, so their joining is no merge.
    acquire_fragments: bool = True
    # The glove's appearance inside a merged blob (:mod:`.appearance`): while it stands
    # alone its pixels are kept; merged with a blue object (a walker, a car passing
    # behind it) it is found by that template near the prediction, and followed when the
    # fit is distinct (its onset then needs no clear surroundings: the object is there).
    look: bool = True
    look_cfg: AppearanceConfig = field(default_factory=AppearanceConfig)
    # A template caught on a piece of that object moves with it: a direction found by
    # the template needs the glove-coloured pixels around it (the object) not to have
    # moved with it (their difference, shifted by its motion, above ``look_rigid`` times
    # unshifted).
    look_rigid: float = 0.6
    look_jump: float = 0.5  # hand sizes the first unmerged measurement may jump by
    # A stroke under way goes on when the glove merges with a passer and its template's
    # first fit continues it (:mod:`.carry`); off, the merge ended and disarmed it (a
    # hand in mid stroke never slows to re-arm: 8 misses of 4 moving sets in a census).
    # Measured (--jobs 1, session 12, against main c69f8ff, merged_carry off): moving
    # sets mov1240 100 -> 103 of 114, mov2311 108 -> 109 of 118, mov2320 102 -> 104 of
    # 115, mov2321 95 -> 98 of 111, mov3732 106 -> 108 of 113, mov4020 107 -> 108 of
    # 119 (618 -> 630 of 690), 0 wrong commands on each. Without the "onset on its own
    # blob" condition (any template fit over the baseline): 633 of 690 with
    # merged_carry as with it, more emissions; kept.
    look_carry: bool = True
    # ... and through at most this many merged frames in a row measured by the moving
    # pixels (no distinct template fit), when their centre continues it (0: off); off,
    # such a frame was ambiguous and the stroke was lost before the debouncer confirmed.
    # Measured with look_carry (--jobs 1, against main c69f8ff, clip-by-clip tools
    # cmp.py/sum.py): moving 630 -> 633 of 690 (mov2321 98 -> 99, mov3732 108 -> 110);
    # both rules against main on the 21 shared sets: all600 201 -> 202 of 213, all4000
    # 204 = 204 of 220, all4001 199 -> 200 of 218, c151000 211 = 211 of 218, c157000
    # 209 = 209 of 219, the 11 mixed sets 532 -> 538 of 1136 (m2101 +2, mix2310 +2,
    # mix3731 +1, mix4010 +1, none lower), no new wrong command (the 4 of m2100 clip 4
    # and the 3 of mix3731 clip 2 are main's, the same clips).
    merged_carry: int = 3
    # A track whose blob grew past the known hand by itself (into pixels that were no
    # blob: not a merge) was dropped as a person or car entering; the glove may be in
    # it, joined by a still blue object uncovered behind it and not learned yet (a
    # small hand: its own area is a fraction of what the arm uncovers). Its template
    # decides first (``look_grown``), as for a merge.
    look_grown: bool = True
    # Colour narrowing (.colour NarrowConfig): once a settled, hand-sized, isolated glove
    # has been learned, prior bins far from its hue/saturation count less (a sleeve or
    # another blue inside the broad prior drops out); relaxes when the glove is lost or
    # the colour correction jumps.
    colour_narrow: bool = True
    # The track's own drift (:mod:`.drift`): no onset from a track whose measured centre
    # has moved steadily, below a stroke's speed, for this many frames in a row without
    # standing still (0: off). A hand starts its strokes from rest; a track slid onto a
    # fragment of a passing car creeps along with it until the fragment's centre jumps.
    onset_drift: int = 6
    # ... nor from a track that never made a stroke, followed blind (an ambiguous frame:
    # merged with a moving object) and not seen at rest since (``drift.settle``): it
    # may have come out on a piece of that object. Tuning seeds 903/904/602: the last 2
    # wrong commands gone, 2 strokes of 392 lost; seed 600 (28 clips) identical. For
    # every track (not only unproven ones) it cost 10 strokes on seed 602.
    onset_after_blind: bool = True
    # A track stuck on a speck (:mod:`.speck`): with no proven hand remembered, an
    # unproven track also gives way to a moving, non-suspect blob this many times its
    # area (0: off), and the seen size it taught is taken back.
    speck_ratio: float = 3.0
    # A stroke ends when its object turns suspect (:mod:`.suspects`): no onset on a
    # suspect object was the rule, a stroke begun a frame before it turned went on.
    suspect_ends: bool = True
    # An object apart from the glove (:mod:`.apart`): a blob at least the glove's size,
    # clear of its window, is not counted as clutter for an onset or a re-entry report.
    clutter_apart: bool = True
    drift: DriftConfig = field(default_factory=DriftConfig)
    # A passing object's own colour (:mod:`.mover_colour`): a blob several times the
    # hand's area loses the pixels of its one flat colour when the glove's template does
    # not share it, so a glove in front of a walker or car stays a blob of its own.
    mover_colour: bool = True
    mover_colour_cfg: MoverColourConfig = field(default_factory=MoverColourConfig)
    # ... a blob new where it was taken out is a piece of that object (suspect, objects.py)
    mover_pieces: bool = True
    # ... nor is the proven glove followed through the merge by its template, coming out
    # of it where the track is predicted, the hand's size (:mod:`.emerged`): within this
    # many glove sizes of the prediction on each axis (0: off). Measured (session 13,
    # --jobs 1, against c12b4bd's /tmp/shared13/base, 39 shared sets): moving 634 -> 641
    # of 690 (mov1240 +1, mov2320 +2, mov2321 +2, mov4020 +2, none lower), 14
    # still-distractor sets 1542 -> 1543 (sm5031 +1), 12 mixed sets 632 -> 635 (m2101 +1,
    # mix1200 +1, mix4010 +1, mix4011 +1, m2102 -1: clip 0, a re-entry's "up" now
    # merged), all600/all4000/all4001/c151000/c157000/a5020/a5021 identical; wrong
    # commands 7 -> 7, the same clips (a5021, mix3731, mix5300).
    emerged_reach: float = 0.5
    # A blind (ambiguous) frame inside a blob standing still does not make the track
    # unsure (:mod:`.blind_still`): a still book has no piece to come out on. Measured
    # (session 13, --jobs 1, with emerged_reach, against emerged_reach alone on the 39
    # shared sets): 4255 -> 4260 strokes (st5003 +1: clip 7's first stroke, mix2310 +3,
    # mix4011 +1, none lower), wrong commands 7 -> 7 (the same clips); old mixed tuning
    # seeds 903/904/602 (6 clips each, regenerated): 44 -> 46 of 145, 0 wrong either way.
    blind_still: bool = True
    mover_colour_min: float = 10.0  # ... only with a remembered hand this many smallest blobs
    # Evidence of the hand (:mod:`.evidence`): a track whose object never made a stroke
    # (rest, a hand length of travel, rest) gives way at once to a blob whose object
    # made one lately, whatever its suspect flag and (with no proven hand remembered) its
    # size, and no track is started on anything else while there is one; its size
    # becomes the seen hand's (a proven hand's size is kept: it is the identity).
    evidence: bool = True
    # ... but a track on the returning hand gives way to no stroke made before its own
    # object appeared (the hand's own, from before it left; .stale_evidence). Measured
    # with ``challenge_bulky`` 0.1 (--jobs 1): mix4010 55 -> 56 of 112 (clip 13: the track
    # flipped between the returning glove and the ghost it left for 12 frames); the nine
    # other mixed sets recall as with ``challenge_bulky`` alone; the figures of both
    # together on the other sets are under ``challenge_bulky``; 0 new wrong commands.
    evidence_fresh: bool = True
    evidence_min_frac: float = 0.001  # ... of a blob this image fraction at least (~77 px^2)
    # An onset needs the track's blob to have been one object (:mod:`.objects`) for this
    # many frames (0: off): the speckled pieces of a passing car that the background
    # half learned are a new object every frame or two, and their suspect flag with them.
    onset_identity: int = 3
    # ... and the borders its blob touches to have stayed the same over the stroke's
    # baseline (:mod:`.left_view`): a blob coming off the border (the hand's part of it
    # leaving the view, a car piece staying) or onto it changes which of its parts are
    # seen, and its centre moves with that (seed 2103 clip 3, a "left" as the hand left
    # and a car piece beside it stayed; clip 0, three "left" of a walker's piece that
    # took the hand's place at the bottom border as it left). Measured (--jobs 1) with
    # ``onset_one_fit`` and ``onset_crept``: see ``onset_crept``. Off alone: 2103 clip 0
    # makes its three wrong "left" again (6 strokes either way).
    onset_border_steady: bool = True
    # ... nor from a track that drifted for ``onset_drift`` frames until it has stood
    # still (:mod:`.left_view`: a car fragment's wobble turned its drift run, which began
    # again, and the "stroke" came at once; moving_distractors seed 1240 clip 0). The
    # block lasts ``onset_drift`` frames after the run (as long as one takes to build
    # up), or until the track stood still. Held until a rest instead, it cost a stroke
    # each on 2101 clips 2 and 12, 2103 clip 12, all600 clip 2, mov1240 clip 12.
    # Measured (--jobs 1) with ``onset_border_steady`` + ``onset_one_fit``, strokes and
    # wrong commands before -> after: m2100 50 -> 49 of 112 (0 -> 0), m2101 50 -> 50 of
    # 113 (1 -> 0), m2102 49 -> 49 of 112 (0), m2103 44 -> 45 of 116 (5 -> 1: clip 2
    # left, a car piece acquired with no proven hand that taught the seen size as it
    # grew), mix1200 49 -> 49 of 115, mix1201 34 -> 33 of 114 (0 -> 0), mov1240
    # 86 -> 85 of 114 (1 -> 0), all600 214 -> 213 of 230, c151000 226 -> 226 of 236,
    # c157000 218 -> 218 of 236 (0 -> 0).
    onset_crept: bool = True
    # ... nor from a centre measured partly by the glove's template and partly by its blob
    # over the stroke's baseline (:mod:`.left_view`: the jump between the two fits is no
    # motion; mixed seed 2101 clip 12, a "left" as the template first fit on a walker;
    # ``onset_border_steady`` removes it too). Off alone: all600 clip 2 7 strokes, not 6.
    onset_one_fit: bool = True
    # Fast strokes (:mod:`.fast_match`). The object registry's second association pass
    # for blobs that moved too far for its first one, within this many object sizes
    # (0: off): a glove stroking or raised back into view at a hand size per frame was a
    # new object every frame and ``onset_identity`` held its onset back. ON with
    # ``fast_known``. Alone (measured at 1.5 by the onset helper) it made wrong commands:
    # mix1201 clip 0 (a big suspect walker broke into a speckle cloud and its largest
    # piece kept its identity, jumping, a "right") and, on the session-9 main, clip 7 (an
    # object born in view already moving shrank and kept its identity, a "right").
    objects_fast_reach: float = 1.5
    # ... only for an object with a history (ObjectsConfig.fast_known): it stood still
    # since it appeared or came in through the border, and is no passer. Both wrong
    # commands above were such objects; the strokes the pass gives back are a glove that
    # rested, then stroked fast, or a hand raised back in. ON. Measured (--jobs 1, one
    # process, against objects_fast_reach 0): fast/leave 1230-1233 281 -> 284 of 289,
    # fast/leave clips of 173000 + 179000 70 -> 73 of 75, fast/leave/mixed seeds
    # 1250-1252 172 -> 176 of 209, mix1200 40 -> 42, mix1201 24 -> 26, all600 199 = 199,
    # c151000 210 = 210, c157000 206 -> 205 (clip 12, through ``reentry_proven``: off it
    # is 206 but 1250 loses one); wrong commands 0 -> 0 everywhere but seed 1250 clip 2,
    # 1 -> 1 (the same "left" at frame 288 with the pass off). All 56 clips of 173000 +
    # 179000: 397 -> 401 of 430, wrong commands 1 -> 0 (179000 clip 26). Of the losses,
    # c157000 clip 12 and 173000 clip 12 (an "up" each) come from ``reentry_proven``, not
    # from the pass; it stays on: without it 179000 clip 26 makes its wrong command again.
    fast_known: bool = True
    # ... and then a re-entry is reported only against a proven hand's remembered size
    reentry_proven: bool = True
    # With nothing known of the hand (no proven hand remembered nor ever, no settled size
    # seen when the track was acquired), an onset needs the track to have seen its blob
    # stand still since it was acquired, or its object to have moved for at most
    # ``prove_rest_within`` frames since it last stood still or appeared
    # (:mod:`.first_proof`): the stroke that proves the first hand starts from rest; a
    # passing car's piece acquired on the move does not (tuning seed 2100 clip 4: 4 wrong
    # "left", its object last still 16 frames before the onset). Measured (--jobs 1,
    # against main c69f8ff, clip by clip): the 21 shared tuning sets of session 12
    # (m2100-m2103, mix1200/1201/2310/3731/4010/4011, mov1240/2311/2320/2321/3732/4020,
    # all600/4000/4001, c151000/157000) identical but m2100 clip 4 (wrong 4 -> 0) and
    # c151000 clip 13 (sky, 8 -> 7 of 9): 2248 -> 2247 of 2998 strokes, wrong 7 -> 3
    # (mix3731 clip 2's remain: see ``out_born``); 16 fresh sets (seeds 5000-5034, 2103
    # strokes, ~150 still-distractor clips) 1983 -> 1978, wrong 1 -> 1 (5021 clip 26):
    # the first stroke of three still-distractor clips (5001/5002/5030 clip 4) whose blob
    # appeared moving 13-15 frames before its onset. That is no clean separation from the
    # car piece's 16: the rule trades those first strokes for the wrong commands.
    # Counting only a rest since acquired (first version): 408 -> 394 of 796 strokes on
    # seven mixed/moving sets; counting a rest but not the blob's appearing: 19 strokes
    # lost on 29 sets (a glove that rested untracked is background and appears as it
    # moves off).
    prove_from_rest: bool = True
    # ... and while the proven hand is out of view (its track lost at the border, none
    # proven since), an onset needs the track's object to have come in through the border
    # or to start from rest (:mod:`.first_proof`): fresh tuning seed 5021 clip 26, a
    # walker's trousers born inside the view as a hand-sized blob, 1 wrong "left"; mix3731
    # clip 2, 3 wrong "left" of a blob born inside while the glove was back in view but
    # not proven again. OFF: measured (--jobs 1, with prove_from_rest, against main
    # c69f8ff) on 16 mixed/moving sets wrong 7 -> 0 (m2100 4 -> 0 is prove_from_rest's,
    # mix3731 3 -> 0) but recall 1150 -> 1141 of 1826: m2103 49 -> 46, mix1200 61 -> 58,
    # mix4010 55 -> 53, m2102, mix2310, mov2320 -1 each, m2101 +2; mov1240, mov2311,
    # mov2321, mov3732, mov4020, mix1201, mix4011 identical. Again with every other
    # session-12 default on (lead, 19 sets: 10 mixed, mix5300/5301, 4 moving, all4000,
    # c151000, c157000): wrong 6 -> 3 (mix3731 3 -> 0; mix5300's 3 stay) for 13 strokes
    # (m2103 -3, mix1200, mix4010, mix5301 -2, m2102, mix2310, mov2320, c157000 -1). The
    # returning hand's blob often breaks into a new object inside the view before its
    # stroke. Session 13: ON with the four narrowings below, which tell it apart (the
    # losses were a hand "lost at the border" while still in view, m2103 clip 9, and a
    # hand back in view but not proven again, mix1200 clip 0, mix5301 clip 7). Measured
    # (--jobs 1, against main c12b4bd, clip by clip): see the session-13 figures in
    # ``onset_body``'s comment (both rules measured together).
    out_born: bool = True
    # ... only for an object that appeared after the hand went out (one in view before
    # is no piece born meanwhile) ...
    out_born_since: bool = True
    # ... and not for a stroke into the view from the border the hand went out by: the
    # hand raised back in, its blob broken into a new object inside the view as it came
    out_born_inward: bool = True
    # ... the hand counted out only when its track, lost at the border, was moving out
    # through it (at the release speed; one lost beside the border as it stroked along
    # it or rested there is still in view) ...
    out_moving: bool = True
    # ... and back in view once a blob of its size came in through the border it went
    # out by (though not proven again yet: its blob may break up inside the view)
    out_back: bool = True
    prove_rest_within: int = 12  # frames (0.4 s): a stroke's onset comes that soon after rest
    # An onset needs the glove-coloured components under the track's window to move
    # little outside it: at most this many times the track's area of their pixels in
    # this frame's difference (:mod:`.moving_body`; 0: off). A piece of a car or walker
    # whose body the background half learned is a window into a moving body of the same
    # blue; a glove's arm is not blue. Mixed seed 5300 clip 11: a car's crescent (6.6)
    # and a patch of it (5.0), 2 wrong "right"; correct onsets there 0 to 1.9, and up to
    # 2.4 at main's emitted correct onsets on m2100, m2101, mix3731, mix5301. Measured
    # (session 13, --jobs 1, with the session-13 ``out_born`` on, against main c12b4bd's
    # baselines clip by clip; full sets, or for m2100, m2101, mix3731, mix5300 and
    # mix5301 the clips where main had an onset either rule judges, the rest unchanged):
    # wrong commands mix5300 3 -> 1 (clip 11's two; clip 4's "right", a car piece
    # acquired moving with only a seen size known, remains), mix3731 3 -> 0, a5021
    # 1 -> 0, 0 -> 0 on every other shared set; recall mix1201 43 -> 42 and mix4011
    # 58 -> 57 (this rule: a glove in front of a moving blue car, 6.0-7.9, and beside a
    # blue walker, 3.4), every other set unchanged (see the session's report). The
    # body's colour would tell those apart (mean BGR L1 to the glove 26-163 there, 14-16
    # for clip 11's pieces) but that margin rests on five onsets: not built.
    onset_body: float = 3.0
    # A stroke under way goes on through a motion-blurred frame (:mod:`.blur`): the
    # window's mask down to this fraction of the track's area (below ``min_fill``) still
    # measures it (0: off). A fast stroke smears the glove, its colour mask shrank to a
    # fifth of the hand and the track coasted, losing the stroke after its first frame
    # or two. ON. Measured (--jobs 1, one process, against the session-9 start): fast/
    # leave tuning seeds 1230-1233 (32 clips) 280 -> 281 of 289 strokes, the fast/leave
    # clips of seeds 173000 + 179000 (8) 69 -> 70 of 75; all600, c151000, c157000 (84
    # clips, all conditions) and mix1200 + mix1201 (24 mixed) identical clip by clip in
    # recall, wrong commands (0, 0, 0; mix1200 2 -> 2, the same clips) and raw accuracy;
    # median latency 67 ms everywhere.
    blur_fill: float = 0.1
    # ... only while the track moves this many hand sizes per frame (a smear's speed)
    blur_speed: float = 0.3
    # The proven hand raised back into view (:mod:`.returning`): a blob in through the
    # bottom border a moment ago, moving, not a passer and the remembered proven hand's
    # size, takes the track from one that never made a stroke (or is acquired with no
    # track); its inward stroke is then judged by the re-entry rules (``reentry``).
    # OFF. Measured ON (with ``hand_return_keep``, --jobs 1, against it off, which is
    # the session-10 start clip by clip on all eight sets below): mix1200 49 -> 51 of
    # 115 strokes, mix1201 34 -> 39 of 114, mixed seeds 2100 + 2101 (28 clips) 100 ->
    # 102 of 225, c151000 210 -> 211 of 218, all600 199, c157000 203, mov1240 86 the
    # same; re-entry "up" strokes of mix1200 + mix1201 5 -> 11 of 47, their "down"
    # strokes out of view 20 -> 21 of 58. Wrong commands 0 -> 0 on mix1200/1201,
    # all600, c151000, c157000, 1 -> 1 on mov1240 and 2101 (the same clips), but 2100
    # 0 -> 3: clip 11 frames 343-357, "left" from a track on a fragment at a
    # passing car's trailing edge, no hand size remembered, 140 frames after the
    # rule's one switch in that clip (to the hand rising in at 204, right). Without
    # ``upward`` (ReturnConfig): 183 -> 196 of 568 on those four sets, mix1201 0 -> 1
    # wrong (clip 5 frame 331, a car roof's piece, 117 frames after the one switch, also
    # right), all600/c151000/c157000/mov1240 identical clip by clip. Each variant moves
    # a latent wrong command of a car fragment somewhere: a knock-on of the background
    # learned differently once the track is on the hand, not the rule's own track
    # (``extent_every`` 3 instead of 4, no rule, makes the very same 3 wrong commands
    # in 2100 clip 11; ``bg_shade`` on makes 2 in mix1201). Seeds 2102 + 2103 (28 more
    # mixed clips): 93 -> 101 of 228, wrong 5 -> 6 (2102 clip 2, frame 321: a track on
    # a piece beside a walker, 150 frames after the one switch there, right).
    # Session 11: 2102 clip 2's came from the hand's size memory lapsing while the
    # returned hand was followed (``hand_return_refresh`` below), and 2100 clip 11's
    # goes with that rule too (a knock-on); with it, ON.
    hand_return: bool = True
    hand_return_cfg: ReturnConfig = field(default_factory=ReturnConfig)
    # ... and a track so acquired, challenged (it is suspect: in through the border), goes
    # on when the acquisition picks its own blob again, as a resting hand's does
    # (``challenge_keep``): a fresh track forgot the stroke it was holding back
    hand_return_keep: bool = True
    # ... and a track so acquired keeps the proven hand's size memory from lapsing while
    # it stays that size (:func:`.returning.still_the_hand`): it is that hand, back in
    # view. Its inward stroke is held back and, when the report fails, never counted as
    # a stroke, so nothing refreshed the memory, which lapsed ``forget_size`` frames
    # after the hand's last counted stroke with the hand still followed, and the tracks
    # after it were judged with no hand size at all. The latent wrong command of 2102
    # clip 2 came that way (the returned hand followed from frame 165, its size
    # forgotten at 216, a bag carried the track off; at 319 a track on the fading ghost
    # of a still object a walker uncovered made a "left"); with the memory kept, the
    # hand's later strokes count again (921 -> 1331 px^2) and the ghost's track is
    # suspect at 319. 2100 clip 11's (a car fragment at frame 343) goes too, but only as
    # a knock-on: the memory lasts 45 frames longer there and the track is elsewhere at
    # 343, so that fragment is no longer judged at all. Measured (--jobs 1) against
    # main (hand_return off), with hand_return on: mix1200 60 -> 60 of 115, mix1201
    # 33 -> 40 of 114, m2100 43 -> 43 of 112 (wrong 4 -> 4, clip 4, as on main), m2101
    # 56 -> 58 of 113, m2102 48 -> 51 of 112, m2103 45 -> 49 of 116, mix2310 54 -> 53 of
    # 114 (clip 7: with the size remembered longer, a later track's "up" onset was held
    # back and never reported), 339 -> 354 of 796 on the seven; wrong 4 -> 4 (hand_return without
    # it: 4 -> 8). mov1240/2311/2320/2321, all600, c151000 identical clip by clip;
    # c157000 +1 (clip 12); wrong 0 -> 0 on each. Mixed seeds 3000 + 3001 (generated
    # after the choice): 86 -> 88 of 226, 0 -> 0 wrong.
    hand_return_refresh: bool = True
    # ... and with no proven hand remembered, the last proven hand's size (never
    # forgotten) still tells the hand rising back in, and taking it restores that memory:
    # the glove did not change size while out of view. The size memory lapses
    # ``forget_size`` frames (3 s) after the last counted stroke so that a stale size
    # gates no direction, but in ``mixed`` clips the track is rarely on the hand before
    # it leaves: of 20 re-entry "up" strokes of mix1200 + mix1201 + m2101 whose hand no
    # track ever reached (hand_return + hand_return_refresh on), 11 had a blob in
    # through the bottom on the hand with no size remembered (13 no size at all). ON.
    # Measured (--jobs 1) against hand_return + hand_return_refresh: mix1200 60 -> 60,
    # mix1201 40 -> 41, m2100 43 -> 47 (wrong 4 -> 4), m2101 58 -> 58, m2102 51 -> 51,
    # m2103 49 -> 49, mix2310 53 -> 54: 354 -> 360 of 796 (main: 339); mixed seeds
    # 3000 + 3001 88 -> 92 of 226 (main: 86); against main, all600, c151000, mov1240/
    # 2311/2320/2321 identical clip by clip, c157000 +1 (clip 12); no new wrong command
    # anywhere.
    hand_return_last: bool = True
    # The proven hand dropping out of view through the bottom border (:mod:`.leaving`):
    # a "down" onset of a track that came onto the bottom border within the baseline,
    # its top edge going down with its centre by ``leave_edge`` of its shift, is
    # reported (``reentry_frames`` frames) past the border guards, when it is the
    # remembered proven hand's size (``reentry_band``), not suspect, alone, its pixels
    # and image moved. ON. Measured (--jobs 1, against it off = the session-10 main,
    # clip by clip): mix1200 60 -> 61 of 115 (clip 13), mix2310 54 -> 55 of 114 (clip
    # 10), mix1201 33, m2100 43, m2101 56, m2102 48, m2103 45, mov1240 100, mov2311 108,
    # mov2320 102, mov2321 95, all600 201/213, c151000 211/218, c157000 208/219 the same
    # clip by clip; wrong commands unchanged everywhere (the 4 of m2100 clip 4). Fresh
    # tuning seeds generated after the choice: 3731 (mixed) 53 -> 54 of 113 (clip 6),
    # 3732 (moving) 106 -> 106 of 113, wrong 3 -> 3 (the same clips). Of the
    # 98 missed "down" strokes out of view on the 7 mixed sets (session-11 census) it
    # can reach only those with the track on the hand (about 40): the rest had the track
    # on another object (39), no mask (13), or a suspect blob (re-entered, or off a
    # walker: ~10), which it does not touch. ``leave_edge`` 1.0: no stroke (motion blur
    # stretches the leading edge: the top edge moves ~0.8 of the centre's shift).
    leave_report: bool = True
    leave_edge: float = 0.5
    # A track's object suspect only as restless (moving steadily since it appeared, not
    # in through the border nor off a mover) is not suspect for the track when it
    # appeared at most this many frames after the track last saw its object at rest
    # (0: off; :mod:`.reborn`): the resting glove's blob re-born as a new object as it
    # moves off (its area halved, in pieces), its stroke blocked as "restless". 12: the
    # 0.4 s of ``prove_rest_within`` (a stroke's onset comes that soon after rest).
    # Measured (--jobs 1, session 13, against main c12b4bd, /tmp/shared13 baselines):
    # twelve mixed sets (mix1200/1201, m2100-m2103, mix2310, mix3731, mix4010/4011,
    # mix5300/5301) 632 -> 635 of 1361 strokes (m2100 clip 10 3 -> 5, mix1200 clip 12
    # 3 -> 4, no clip lower), wrong commands 6 -> 5 (mix5300 clip 4 lost its one); all600,
    # c151000, c157000, all4000, all4001, six moving-distractor sets and sixteen
    # still-distractor sets (a5020 ... st5004) identical in strokes and wrong commands.
    reborn_rest: int = 12
    segment: SegmentConfig = field(default_factory=SegmentConfig)
    track: TrackConfig = field(default_factory=TrackConfig)


@dataclass(frozen=True)
class _Window:
    """Mask moments in a square window: centre (px), area (px^2), bounds (px)."""

    x: float
    y: float
    area: float
    x0: int
    y0: int
    x1: int
    y1: int


def _window(mask: Image, cx: float, cy: float, half: float) -> _Window:
    hh, ww = mask.shape[:2]
    x0, y0 = max(int(cx - half), 0), max(int(cy - half), 0)
    x1, y1 = min(int(cx + half) + 1, ww), min(int(cy + half) + 1, hh)
    if x1 <= x0 or y1 <= y0:
        return _Window(cx, cy, 0.0, x0, y0, x0, y0)
    m = cv2.moments(mask[y0:y1, x0:x1], binaryImage=True)
    if m["m00"] < 1:
        return _Window(cx, cy, 0.0, x0, y0, x1, y1)
    return _Window(
        x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"], float(m["m00"]), x0, y0, x1, y1
    )


def mean_shift(mask: Image, cx: float, cy: float, half: float, iters: int = 4) -> _Window:
    """Centre of the mask mass a ``2 * half`` px square window settles on from (cx, cy)."""
    win = _window(mask, cx, cy, half)
    for _ in range(iters - 1):
        if win.area < 1 or abs(win.x - cx) + abs(win.y - cy) < 0.25:
            break
        cx, cy = win.x, win.y
        win = _window(mask, cx, cy, half)
    return win


Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (px, end exclusive)


def _union(a: Box, b: Box | None) -> Box:
    if b is None:
        return a
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def _touching_extent(mask: Image, win: _Window, reach: int) -> Box | None:
    """Bounding box of the mask's regions that reach into ``win``, cut to ``reach`` px
    around it (labelled in a small crop: a full-frame labelling costs ~0.3 ms)."""
    hh, ww = mask.shape[:2]
    x0, y0 = max(win.x0 - reach, 0), max(win.y0 - reach, 0)
    x1, y1 = min(win.x1 + reach, ww), min(win.y1 + reach, hh)
    if x1 <= x0 or y1 <= y0:
        return None
    _, labels, stats, _ = _label(mask[y0:y1, x0:x1])
    ids = labels_in(labels[win.y0 - y0 : win.y1 - y0, win.x0 - x0 : win.x1 - x0])
    st = stats[ids[ids > 0]]
    if len(st) == 0:
        return None
    bx0, by0, bx1, by1 = _box(st)
    return (x0 + bx0, y0 + by0, x0 + bx1, y0 + by1)


def _inward(stats: Image, width: int, height: int) -> set[Gesture]:
    """Directions pointing into the view from the image borders these components
    (cv2 stats rows) touch: "up" for the bottom border, "right" for the left one..."""
    out: set[Gesture] = set()
    if len(stats) == 0:
        return out
    x0, y0 = stats[:, cv2.CC_STAT_LEFT], stats[:, cv2.CC_STAT_TOP]
    if (x0 <= 0).any():
        out.add("right")
    if (y0 <= 0).any():
        out.add("down")
    if (x0 + stats[:, cv2.CC_STAT_WIDTH] >= width).any():
        out.add("left")
    if (y0 + stats[:, cv2.CC_STAT_HEIGHT] >= height).any():
        out.add("up")
    return out


@functools.cache
def _weighted_above(weight: float, level: int) -> int:
    """Smallest uint8 difference ``d`` with ``convertScaleAbs(d, alpha=weight)`` above
    ``level`` (``cv2.threshold`` compares a uint8 image with the floor of its float
    threshold: pass that floor); 256 when there is none. From OpenCV's own rounding of
    every level."""
    levels = cv2.convertScaleAbs(np.arange(256, dtype=np.uint8).reshape(1, -1), alpha=weight)
    above = np.flatnonzero(levels.ravel() > level)
    return int(above[0]) if len(above) else 256


Scalar = Sequence[float]  # what cv2.mean returns: four channel means


def _mean_again(img: Image, now: Image, kept: tuple[Image, Scalar] | None) -> Scalar:
    """``cv2.mean(img)`` of last frame's image ``img``: ``kept`` (image, mean) when it was
    taken of that very image object, unless that is also this frame's image ``now`` (a
    caller reusing one buffer). A pass over an image no longer in cache saved (the
    detector keeps last frame's images as they were: it never writes into them)."""
    if kept is not None and kept[0] is img and img is not now:
        return kept[1]
    return cv2.mean(img)


def _box(stats: Image) -> Box:
    """Bounding box of these components (cv2 stats rows, at least one)."""
    x0, y0 = stats[:, cv2.CC_STAT_LEFT], stats[:, cv2.CC_STAT_TOP]
    x1 = x0 + stats[:, cv2.CC_STAT_WIDTH]
    y1 = y0 + stats[:, cv2.CC_STAT_HEIGHT]
    return (int(x0.min()), int(y0.min()), int(x1.max()), int(y1.max()))


def _window_inward(box: Box, width: int, height: int) -> set[Gesture]:
    """:func:`_inward` of a box (x0, y0, x1, y1) clipped to the image."""
    x0, y0, x1, y1 = box
    out: set[Gesture] = set()
    if x0 <= 0:
        out.add("right")
    if y0 <= 0:
        out.add("down")
    if x1 >= width:
        out.add("left")
    if y1 >= height:
        out.add("up")
    return out


@dataclass(frozen=True)
class _Components:
    """Connected components of the mask (cv2 label image, stats and centroids)."""

    labels: Image
    stats: Image
    centroids: Image


def _label(mask: Image) -> tuple[int, Image, Image, Image]:
    """8-connected labelling with Grana's block-based algorithm (BBDT): the same labels,
    numbered in the same raster order, as OpenCV's default (Spaghetti) on this
    detector's sparse masks, at a third of its cost (0.12 against 0.34 ms at 320x240,
    OpenCV 5.1: the largest single cost of a frame)."""
    n, labels, stats, cents = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask, 8, cv2.CV_32S, cv2.CCL_BBDT
    )
    return int(n), labels, stats, cents


def _components(mask: Image) -> _Components:
    _, labels, stats, cents = _label(mask)
    return _Components(labels, stats, cents)


def _member(comps: _Components, ids: Image, box: Box) -> Image:
    """0/255 (uint8) over ``box`` (x0, y0, x1, y1) of the label image: the pixels of the
    components ``ids``. A lookup table by label (``np.isin`` sorts: ~10x dearer)."""
    x0, y0, x1, y1 = box
    table = np.zeros(len(comps.stats), np.uint8)
    table[ids] = 255
    out: Image = table[comps.labels[y0:y1, x0:x1]]
    return out


@dataclass
class _Blob:
    label: int
    x: float
    y: float
    area: float
    x0: int
    y0: int
    w: int
    h: int


class RobustDetector:
    """The default detector; ``process(frame)`` per frame, causal."""

    def __init__(self, glove: GloveConfig | None = None, cfg: RobustConfig | None = None) -> None:
        self.glove = glove or GloveConfig()
        self.cfg = cfg or RobustConfig()
        self.reset()

    def reset(self) -> None:
        self.seg = Segmenter(self.glove, self.cfg.segment)
        self.track: Track | None = None
        self.prev_grey: Image | None = None
        self.prev_small: Image | None = None  # last analysis image (colour motion)
        # (image, its cv2.mean) of the last grey / analysis image whose mean was taken:
        # the next frame's flicker compensation needs it again (:func:`_mean_again`)
        self.grey_mean: tuple[Image, Scalar] | None = None
        self.small_mean: tuple[Image, Scalar] | None = None
        # (corrected BGR, mask) of the last ``baseline + 1`` frames: the onset image check
        self.past: deque[tuple[Image, Image]] = deque(maxlen=self.cfg.track.baseline + 1)
        self.blue_age: Image | None = None  # frames each pixel has been glove-coloured (sat.)
        self.frames = 0
        self.hand_area: float | None = None  # px^2 (analysis) of the last proven hand
        self.last_hand: float | None = None  # ... never forgotten (``hand_return_last``)
        self.seen_area: float | None = None  # px^2 of the last settled track, any
        self.unseen = 0  # frames since a settled track was last measured
        self.background = Background(self.cfg)  # the known, still background
        self.freeze: Box | None = None  # not learned next frame
        self.freeze_core: Box | None = None  # the track's own window within it
        self.extent: Box | None = None  # glove-coloured surroundings of the track (cached)
        self.prev_labels: Image | None = None  # component labels of the previous frame
        self.untracked = 0  # frames since a confirmed track was last measured
        # every blob followed: who is passing by (:mod:`.objects`)
        self.objects = Objects(
            ObjectsConfig(
                fast_reach=self.cfg.objects_fast_reach,
                fast_known=self.cfg.fast_known,
            )
        )
        self.things: dict[int, Thing] = {}  # this frame's blob label -> followed object
        self.entry_dirs: set[Gesture] = set()  # inward directions of the borders it touched
        self.reentry_slow = 0  # frames in a row the deferred stroke has been below onset
        self.look = GloveAppearance(self.cfg.look_cfg)  # the glove's template (appearance.py)
        self.looked = False  # this frame's glove was found by its template (merged)
        self.was_looked = False  # ... and last frame's
        self.bgr: Image | None = None  # this frame's corrected colour image
        self.drift = Drift(self.cfg.drift)  # the track's steady slow motion (drift.py)
        self.thing_age: int | None = None  # frames the track's blob has been one object
        self.carved: list[Box] = []  # boxes of blobs a passing object's colour left (this frame)
        self.seen_before: float | None = None  # seen_area when the track was acquired
        self.replaying = False  # this frame's direction is a re-entry's held-back stroke
        self.came_in = False  # the track's object is suspect as one that came in (suspects.py)
        self.prev_stats: Image | None = None  # their cv2 stats (apart.py)
        self.challenger_of: Thing | None = None  # the object challenging the track (.challenge)
        self.track_thing: Thing | None = None  # the object the track last stood on alone
        self.dropped: Track | None = None  # the track given up this frame (.returning)
        self.hand_out = False  # a proven track was lost at the border, none proven since
        self.colour_now: Image | None = None  # this frame's colour mask (.moving_body)
        self.out_dirs: set[Gesture] = set()  # inward from the border the hand went out by
        self.out_at = 0  # ... at this frame
        self.motion_now: Image | None = None  # ... and frame difference

    @property
    def colour(self) -> ColourModel:
        """The adaptive glove colour model (calibration reads what it learned)."""
        return self.seg.colour

    def _blobs(self, comps: _Components, shape: tuple[int, int]) -> list[_Blob]:
        lo = self.cfg.min_area_frac * shape[0] * shape[1]
        keep = (np.flatnonzero(comps.stats[1:, cv2.CC_STAT_AREA] >= lo) + 1).tolist()
        if not keep:
            return []
        # (Python numbers of the kept rows in one conversion: indexing numpy scalars one
        # by one cost ~1 us each, a mixed scene has dozens of blobs)
        st, ce = comps.stats[keep].tolist(), comps.centroids[keep].tolist()
        return [
            _Blob(i, float(c[0]), float(c[1]), float(r[4]), r[0], r[1], r[2], r[3])
            for i, r, c in zip(keep, st, ce, strict=True)
        ]

    def _acquire_score(
        self,
        b: _Blob,
        shape: tuple[int, int],
        motion: Image | None,
        before: bool = False,
    ) -> float:
        """How hand-like a blob is: hand-sized, not box-shaped, moving (0: never).
        ``before``: with no proven hand, gate its size by the seen size from before the
        track was acquired (:mod:`.speck`), not ``seen_area``."""
        hh, ww = shape
        if motion is None or b.area / (hh * ww) > self.cfg.max_area_frac:
            return 0.0
        thing = self.things.get(b.label)
        if self.cfg.passers and thing is not None and thing.passer:
            return 0.0  # it has moved steadily for longer than any stroke: passing by
        # came in through the border or off a walker and never stood still: taken only
        # when nothing else moves (its strokes need a start from rest anyway)
        suspect = self.cfg.suspect_weight if thing is not None and thing.suspect else 1.0
        gate = self.cfg.size_gate
        seen_area = self.seen_before if before else self.seen_area
        ref = self.hand_area if self.hand_area is not None else seen_area
        if gate > 0 and ref is not None and b.area > gate * ref:
            return 0.0  # a passing person or car is several times the known hand's size
        fill = b.area / max(b.w * b.h, 1)
        boxy = 1.0 if fill < 0.8 else max(0.0, 1.0 - (fill - 0.8) * 4.0)  # books, flags
        border = 0.5 if (b.x0 == 0 or b.y0 == 0 or b.x0 + b.w >= ww or b.y0 + b.h >= hh) else 1.0
        roi = motion[b.y0 : b.y0 + b.h, b.x0 : b.x0 + b.w]
        moving = float(np.count_nonzero(roi)) / max(b.area, 1.0)
        if moving < 0.08:  # never acquire something that does not move at all
            return 0.0
        return float(suspect * boxy * border * (0.05 + min(moving, 1.0)) * np.sqrt(b.area))

    def _challenged(
        self, blobs: list[_Blob], t: Track, shape: tuple[int, int], motion: Image | None
    ) -> bool:
        """True when a still (or alien) track should give way to another, moving
        hand-sized blob.

        A still blue book acquired while the hand rested would otherwise hold the track
        for ever; a hand that rests does not lose it, because the challenger must move
        for several frames in a row, be of a similar size and lie outside the track.
        """
        unsized = self.cfg.challenge_unsized and not self._hand_sized(t)
        plain = t.is_still() or t.alien or unsized or (self.cfg.challenge_suspect and t.suspect)
        # a track on a speck (.speck): only with no proven hand remembered
        speck = self.cfg.speck_ratio > 0 and not t.proven and self.hand_area is None
        if not (plain or speck) or motion is None:
            t.challenger = 0
            return False
        best = 0.0
        best_of: Thing | None = None  # the followed object of the best challenger
        by_speck = False
        floor = challenge_floor(
            0.3, self.cfg.challenge_bulky, t.proven or unsized, self.hand_area is not None
        )
        # of a similar size to the hand, when one is remembered: a still fragment (of a
        # walker, of noise) would otherwise keep the one track from a hand 20x its size
        ref = t.area
        if self.cfg.challenge_by_hand and self.hand_area is not None and (not t.proven or unsized):
            ref = self.hand_area
        for b in blobs:
            inside = abs(b.x - t.x) < t.size and abs(b.y - t.y) < t.size
            if inside:
                continue
            other = self.things.get(b.label)
            if speck and b.area >= 3.0 * ref:
                roi = motion[b.y0 : b.y0 + b.h, b.x0 : b.x0 + b.w]
                suspect = other is not None and other.suspect
                if outgrown(t.area, b.area, cv2.countNonZero(roi), suspect, self.cfg.speck_ratio):
                    score = self._acquire_score(b, shape, motion, before=True)
                    by_speck = by_speck or score > 0
                    if score > best:
                        best, best_of = score, other
                continue
            if not plain or not floor < b.area / ref < 3.0:
                continue
            walker = t.suspect and not t.is_still() and other is not None and other.suspect
            if walker and not (self.cfg.challenge_speck_suspect and unsized):
                continue  # one walker does not give way to another
            roi = motion[b.y0 : b.y0 + b.h, b.x0 : b.x0 + b.w]
            if np.count_nonzero(roi) > 0.3 * b.area:
                score = self._acquire_score(b, shape, motion)
                if score > best:
                    best, best_of = score, other
        same = self.cfg.challenge_same and self._resting_hand(t)
        t.challenger, self.challenger_of = challenged_for(
            t.challenger, self.challenger_of, best_of, best > 0, same
        )
        if t.challenger >= 3 and by_speck:
            # the speck's size was no hand's: the memory from before it comes back
            self.seen_area, self.unseen = self.seen_before, 0
        return t.challenger >= 3

    def _resting_hand(self, t: Track) -> bool:
        """Whether a challenged track is a glove at rest between strokes (:mod:`.challenge`):
        it made a stroke, is the remembered hand's size and not on a suspect object. A
        track on another object (a flag after a re-entry, a walker) is challenged as
        before: the glove coming back is a new object often, as its pieces join."""
        return t.proven and not t.suspect and not t.alien and self._hand_sized(t)

    def _motion(self, small: Image) -> Image | None:
        grey = cv2.cvtColor(small, cv2.COLOR_BGR2GRAY)
        prev, self.prev_grey = self.prev_grey, grey
        prev_small, self.prev_small = self.prev_small, small
        if prev is None or prev.shape != grey.shape:
            return None
        if self.cfg.flicker_comp:
            # Flicker and auto-exposure scale the whole frame; uncorrected, every bright
            # still pixel (a blue flag) would count as moving.
            before = _mean_again(prev, grey, self.grey_mean)
            self.grey_mean = (grey, cv2.mean(grey))
            gain = (float(self.grey_mean[1][0]) + 1.0) / (float(before[0]) + 1.0)
            # (a gain within 0.4/255 of one moves no level 0..255 by half a level: the
            # rounded result is the image itself, ~15 us saved in steady light)
            if abs(gain - 1.0) * 255.0 >= 0.4:
                prev = cv2.convertScaleAbs(prev, alpha=gain)
        diff = cv2.absdiff(grey, prev)
        thr = self._motion_threshold(diff)
        _, moving = cv2.threshold(diff, thr, 255, cv2.THRESH_BINARY)
        if self.cfg.motion_colour and prev_small is not None:
            moving = cv2.bitwise_or(moving, self._colour_moving(small, prev_small, thr))
        return moving

    def _colour_moving(self, small: Image, prev: Image, thr: float) -> Image:
        """Pixels (0/255) whose largest frame difference of B, G and R (each brought to
        the current frame's channel mean, as the grey one is for flicker), counted at
        ``motion_colour_weight``, is above ``thr``.

        The threshold stays the grey one's (a dim scene's noise floor is measured on the
        grey difference). Weighting (``convertScaleAbs``, rounded) is monotonic, so it
        is a threshold on each channel's raw difference (:func:`_weighted_above`): one
        inRange instead of split, two maxima, the weighting and a threshold (~0.15 ms
        at 320x240; the same mask as thresholding the weighted largest difference).
        """
        if self.cfg.flicker_comp:
            mp = _mean_again(prev, small, self.small_mean)
            mc = cv2.mean(small)
            self.small_mean = (small, mc)
            gains = [(mc[i] + 1.0) / (mp[i] + 1.0) for i in range(3)]
            # (within 1 % of one a gain moves no level by more than 2.5, weighted 1.3:
            # the transform, ~40 us, is skipped in the steady light of most frames)
            if max(abs(v - 1.0) for v in gains) > 0.01:
                prev = cv2.transform(prev, np.diag(gains).astype(np.float32))
        lo = _weighted_above(self.cfg.motion_colour_weight, math.floor(thr))
        if lo == 0 or lo > 255:  # every pixel, none (inRange cannot take a bound of -1)
            return np.full(small.shape[:2], 255 if lo == 0 else 0, np.uint8)
        return any_above(cv2.absdiff(small, prev), lo - 1)

    def _motion_threshold(self, diff: Image) -> float:
        """Grey levels of frame difference that count as motion.

        ``motion_thr`` in a lit scene. A dim scene's glove (value ~30 of 255) changes the
        raw image by a fraction of what a lit one does, so the threshold is divided by
        the exposure gain the segmenter applies to bring the scene to a normal level
        (without it a dim glove never "moves": it was never acquired), but kept above
        the sensor noise (``motion_noise`` times the median difference), which that gain
        does not lift.
        """
        thr = float(self.cfg.motion_thr)
        gain = float(self.seg.gains.mean())
        if not self.cfg.motion_exposure or gain <= 1.0:
            return thr
        thr /= gain
        if self.cfg.motion_noise > 0:
            thr = max(thr, self.cfg.motion_noise * median_u8(diff[::4, ::4]))
        return min(thr, float(self.cfg.motion_thr))

    def _foreground(
        self, bgr: Image, motion: Image | None = None, colour: Image | None = None
    ) -> Image | None:
        """Pixels (0/255) that may be the glove: all but the known, still background
        (:mod:`.background`), learned everywhere but under the confirmed glove."""
        return self.background.foreground(
            bgr,
            self.frames,
            self.freeze,
            self.freeze_core,
            motion,
            colour,
            self._on_still_objects,
        )

    def _on_still_objects(self, cand: Image) -> Image:
        """The candidates (0/255) that lie on blobs of the last frame whose object
        (:mod:`.objects`) has stood still for ``bg_ghost`` frames, or on no followed
        object at all (a speck below the smallest blob).

        A pixel inside a uniformly coloured object does not change while the object
        moves: a walker's blue shirt is "still" pixel by pixel. Learned, it broke the
        walker into moving fragments at its edges (moving_distractors, seed 703: 0 -> 9
        wrong commands); the object as a whole moves.
        """
        labels = self.prev_labels
        if labels is None or labels.shape != cand.shape:
            return cand
        ys, xs = np.nonzero(cand)
        labs = labels[ys, xs]
        moving = [
            lab
            for lab in np.unique(labs)
            if lab > 0
            and (th := self.things.get(int(lab))) is not None
            and th.still < self.cfg.bg_ghost
        ]
        if not moving:
            return cand
        drop = np.isin(labs, moving)
        out = cand.copy()
        out[ys[drop], xs[drop]] = 0
        return out

    def _freeze_window(self, win: _Window | None, ambiguous: bool, colour: Image) -> None:
        """The region the background must not learn next frame: the confirmed glove.

        That is the track's window plus every glove-coloured region (``colour``: the
        colour mask before the background is taken out) it touches, within
        ``freeze_reach`` track sizes. A track on a fragment of the hand (the rest already
        learned, or not yet seen) would otherwise protect only the fragment, and the rest
        of the resting hand would fade into the background at every hold.
        """
        t = self.track
        if win is None or t is None or ambiguous or t.age < self.cfg.track.warmup:
            self.freeze = self.extent = self.freeze_core = None
            return
        if not t.proven and (t.is_still() or self._idle(t)):
            # a still track that never made a stroke may be a blue object acquired by
            # mistake: let the background learn it (a speckled one jitters: .idle)
            self.freeze = self.extent = self.freeze_core = None
            return
        m = int(0.6 * t.size) + 2
        hh, ww = colour.shape[:2]
        box = (max(win.x0 - m, 0), max(win.y0 - m, 0), min(win.x1 + m, ww), min(win.y1 + m, hh))
        self.freeze_core = box
        if self.extent is None or self.frames % self.cfg.extent_every == 0:
            # labelling the glove's surroundings costs ~0.2 ms; a resting hand fades
            # into the background over ``bg_static`` frames, so a box a few frames old
            # protects it as well
            self.extent = _touching_extent(colour, win, int(self.cfg.freeze_reach * t.size))
        self.freeze = _union(box, self.extent)

    def _idle(self, t: Track) -> bool:
        """The unproven track went nowhere for the last second (:mod:`.idle`)."""
        maxlen = t.recent.maxlen or 0
        return went_nowhere(t.recent, maxlen, t.size, self.cfg.freeze_idle)

    def _remember_size(self, t: Track | None, ambiguous: bool, alone: bool = True) -> None:
        """Keep the hand's area from settled tracks; forget it after ~3 s without one.

        Two memories: ``seen_area`` from any settled track (it only keeps a much bigger
        blob, a person walking in, from being acquired) and ``hand_area`` from tracks
        that made a stroke (the identity: it gates directions). A still flag acquired
        before the background was known, or a resting hand's trembling fragment, would
        otherwise define a hand size that gates the real hand out.

        ``alone``: the track stands alone (:meth:`_isolated`). Only then does it teach the
        hand's size; a glove with other glove-coloured foreground around it may be
        growing into a walker that is merging with it slowly (its area follows, frame by
        frame, within the usual bounds), and the memory is held meanwhile.
        """
        settled = t is not None and not ambiguous and t.age >= self.cfg.track.warmup
        # the size is learned only from blobs cut out of a known background
        settled = settled and (not self.cfg.background or self.frames >= self.cfg.bg_static)
        ok = t is not None and settled and not t.missed
        if t is not None and ambiguous:
            t.was_ambiguous = True
        # A fragment or a ghost (a blue flag uncovered by the arm) merges with what
        # surrounds it and is followed for a few frames at a time between ambiguous
        # ones; it taught a size a tenth of the hand's, and the size gate then kept the
        # real hand from being acquired for 3 s.
        clean = ok and t is not None and not (self.cfg.seen_clean and t.was_ambiguous)
        self.seen_area, self.unseen = self._remembered(self.seen_area, self.unseen, t, clean)
        proven = ok and t is not None and t.proven
        if proven and not alone and self.cfg.teach_alone:
            return
        if t is not None and t.proof_area is not None:
            proven = proven and t.area <= self.cfg.teach_band[1] * t.proof_area
        self.hand_area, self.untracked = self._remembered(self.hand_area, self.untracked, t, proven)
        if self.hand_area is not None:
            self.last_hand = self.hand_area
        if self.cfg.hand_return_refresh and ok and t is not None:
            if still_the_hand(t.returned, t.alien, t.area, self.hand_area, self.cfg.teach_band):
                self.untracked = 0  # the proven hand itself, back in view (.returning)

    def _remembered(
        self, mem: float | None, idle: int, t: Track | None, ok: bool
    ) -> tuple[float | None, int]:
        """One size memory after this frame: (area or None, frames without an update)."""
        # A track acquired with no hand in memory defines the hand; one acquired while a
        # hand was remembered must match it (a walker after a loss does not redefine it).
        free = t is not None and t.ref is None
        consistent = t is not None and (
            free or mem is None or (not t.alien and in_band(t.area, mem, self.cfg.teach_band))
        )
        if ok and consistent and t is not None:
            return (t.area if mem is None else 0.9 * mem + 0.1 * t.area), 0
        idle += 1
        return (None if idle > self.cfg.forget_size else mem), idle

    def _classify(self, mask: Image, t: Track, moved: bool) -> Gesture:
        """The track's direction; a new onset must also come from a glove standing
        alone (checked only then)."""
        before = t.direction
        self.replaying = t.replay > 0
        if t.replay > 0:
            t.replay -= 1
            return t.direction
        t.looks.append(self.looked)
        t.borders.append(frozenset(t.border_dirs))
        raw = t.classify(allow_onset=moved)
        if raw != "none" and before == "none" and self._leaving(mask, t, raw):
            t.replay = self.cfg.reentry_frames - 1  # reported as a re-entry's (.leaving)
            self.replaying = True
            return raw
        if raw != "none" and before == "none":
            # found by its template inside a merged blob, the glove's surroundings are
            # the object it merged with, and its image fits where its centre moved to
            looked = self.looked
            blocked = not self._may_start(t, raw)
            if self.cfg.onset_one_fit and not one_fit(t.looks):
                t.direction = raw = "none"  # a jump between two fits, no motion (.left_view)
            elif (not looked and not self._isolated(mask, t, apart=True)) or blocked:
                self._defer(t, raw, mask.shape[:2])
                t.direction = raw = "none"
                self.reentry_slow = 0  # still at an onset's speed: the stroke goes on
            elif self.cfg.onset_translate > 0 and not t.translated(raw, self.cfg.onset_translate):
                t.direction = raw = "none"
            elif not looked and self.cfg.onset_image > 0 and not self._image_moved(t):
                t.direction = raw = "none"
            elif not looked and self._on_moving_body(t):
                t.direction = raw = "none"  # a piece of a moving blue body (.moving_body)
        elif raw == "none" and self._reentered(mask, t):
            raw = t.direction
            self.replaying = True
        return raw

    def _leaving(self, mask: Image, t: Track, raw: Gesture) -> bool:
        """Whether the onset ``raw`` is the proven hand going out through the bottom
        border (:mod:`.leaving`): reported past the border guards."""
        cfg = self.cfg
        if not cfg.leave_report or not came_onto_bottom(raw, list(t.borders)):
            return False
        if self.looked or t.merged or t.alien or t.suspect or self.hand_area is None:
            return False
        if cfg.onset_one_fit and not one_fit(t.looks):
            return False  # a jump between the template's fit and the blob's (.left_view)
        if not in_band(t.area, self.hand_area, cfg.reentry_band):
            return False  # not the remembered proven hand's size (the identity)
        if not top_edge_moved(list(t.boxes), list(t.history), cfg.leave_edge):
            return False
        if not self._may_start(t, raw, borders=False):
            return False
        if not self._isolated(mask, t, apart=True):
            return False
        return cfg.onset_image <= 0 or self._image_moved(t)

    def _on_moving_body(self, t: Track) -> bool:
        """:mod:`.moving_body`: the glove-coloured components under the track's window
        move outside it by more than ``onset_body`` times its area (this frame's colour
        mask and frame difference)."""
        if self.cfg.onset_body <= 0 or self.colour_now is None or self.motion_now is None:
            return False
        half = self.cfg.window * t.size
        box = (int(t.x - half), int(t.y - half), int(t.x + half) + 1, int(t.y + half) + 1)
        moving = body_moving(self.colour_now, self.motion_now, box)
        return on_moving_body(moving, t.area, self.cfg.onset_body)

    def _image_moved(self, t: Track) -> bool:
        """Whether the frames agree with the track's shift over the baseline: the glove's
        pixels then (its mask in a window around its centre then), moved by the shift of
        its centre, match the image now better than (``onset_image`` times) unmoved.
        True when the frames do not cover the baseline."""
        n = self.cfg.track.baseline + 1
        if len(self.past) < n or len(t.history) < n:
            return True
        (x0, y0), (x1, y1) = t.history[0], t.history[-1]
        dx, dy = int(round(x1 - x0)), int(round(y1 - y0))
        then, mask = self.past[0]
        now = self.past[-1][0]
        if now.shape != then.shape:
            return True
        hh, ww = mask.shape[:2]
        half = int(self.cfg.window * t.size) + 1
        xa, ya = max(int(x0) - half, 0, -dx), max(int(y0) - half, 0, -dy)
        xb, yb = min(int(x0) + half + 1, ww, ww - dx), min(int(y0) + half + 1, hh, hh - dy)
        if xb - xa < 2 or yb - ya < 2:
            return True
        m = mask[ya:yb, xa:xb]
        if cv2.countNonZero(m) < 8:
            return True
        still, moved = shift_difference(then, now, m, (xa, ya, xb, yb), dx, dy)
        return moved <= self.cfg.onset_image * still

    def _defer(self, t: Track, raw: Gesture, shape: tuple[int, ...]) -> None:
        """Hold back a stroke blocked only because its object came in through the border
        (:meth:`_reentered` lets it through later), when it points away from the nearest
        border: a hand raised back into view comes in with its arm, from the edge."""
        if not self.cfg.reentry or t.deferred is not None or not t.via_border:
            return
        crept = self.cfg.onset_crept and t.crept > 0
        if self.cfg.reentry_drift and (crept or self.drift.drifting(self.cfg.onset_drift)):
            return  # crept steadily into its "stroke": a walker coming in (.suspects)
        if self.cfg.reentry_sides and self.entry_dirs:
            # the border its blob touched while followed (a hand raised back in near a
            # corner is nearer to the side border than to the bottom it came through)
            inward = raw in self.entry_dirs
        else:
            h, w = shape
            gaps = {"up": h - t.y, "down": t.y, "left": w - t.x, "right": t.x}
            inward = min(gaps, key=lambda d: gaps[d]) == raw
        if inward:
            t.deferred = (raw, self.frames)
            self.reentry_slow = 0

    def _reentered(self, mask: Image, t: Track) -> bool:
        """Whether a held-back inward stroke (:meth:`_defer`) is a hand coming back: its
        stroke ended within ``reentry_within`` frames of the onset (a walker does not
        stop; a hand ends its stroke and rests), wholly in view, alone and the size of
        the hand remembered from before it left. It is then reported for
        ``reentry_frames`` frames, late but inside the stroke's 0.5 s grace.

        The end (``reentry_prompt``) is the track's own speed below the onset speed for
        ``reentry_slow`` frames in a row, reached about when the labels' stroke ends (a
        hand decelerates from 30 % to ~10 % of its peak speed in a frame or two); a
        report still not possible ``reentry_late`` frames after it would land outside
        that grace and is dropped (a missed stroke, not a wrong command). Waiting until
        the object stood still (the alternative) added the lag of its filtered speed and
        three still frames: ~10 frames after the stroke, once past the 15-frame grace.
        """
        if t.deferred is None:
            return False
        direction, since = t.deferred
        if self.frames - since > self.cfg.reentry_within:
            t.deferred = None
            return False
        if t.age < self.cfg.track.warmup:
            return False  # no speed measured yet (a track restarted on it: .returning)
        if self.cfg.reentry_prompt:
            self.reentry_slow += 1
            if self.reentry_slow > self.cfg.reentry_late:
                t.deferred = None
                return False
            if self.reentry_slow < self.cfg.reentry_slow:
                return False
        elif t.suspect:
            return False
        if t.at_border or t.missed or t.merged:
            return False
        t.deferred = None
        mem = self.hand_area if self.hand_area is not None else self.seen_area
        if self.cfg.objects_fast_reach > 0 and self.cfg.reentry_proven:
            # an object followed in fast keeps the border it came through (.fast_match):
            # held-back strokes are many more, and only a hand proven before it left
            # comes back (a walker's seen size made a wrong "left", seed 1201 clip 0)
            mem = self.hand_area
        if mem is None or not in_band(t.area, mem, self.cfg.reentry_band):
            return False
        if not self._isolated(mask, t, apart=True):
            return False
        if self.cfg.reentry_along and t.recent:
            x0, y0 = t.recent[0]  # up to a second ago: before the stroke came in
            dom = self.cfg.track.dominance
            if not moved_along(direction, t.x - x0, t.y - y0, 0.25 * t.size, dom):
                return False  # it did not go that way (a jump of a merged centre)
        t.direction = direction
        t.replay = self.cfg.reentry_frames - 1
        return True

    def _on_passer(self, comps: _Components, t: Track) -> bool:
        """Note whether the track's own blob is a suspect object (:mod:`.objects`), and
        return True when it is a passer-by: the track follows a walker, not the hand.
        A glove merged with a walker is not judged (the merged blob may carry either's
        identity)."""
        self.thing_age = None
        if t.merged or t.missed or not t.ids:
            return False
        label = max(t.ids, key=lambda i: int(comps.stats[i, cv2.CC_STAT_AREA]))
        thing = self.things.get(label)
        if thing is None or thing.area > self.cfg.grow * t.area:
            return False
        self.track_thing = thing
        self.thing_age = thing.age
        t.saw_still = saw_still(t.saw_still, thing.still, self.objects.cfg.rest_frames)
        t.suspect = thing.suspect
        frame = self.objects.frame - 1  # (the objects' update of this frame is done)
        if thing.still >= self.objects.cfg.rest_frames:
            t.rest_at = frame
        restless_only = thing.suspect and not (thing.entered or thing.passer)
        if rest_vouches(restless_only, frame - thing.age, t.rest_at, self.cfg.reborn_rest):
            t.suspect = False  # the glove's blob re-born as it left its rest (.reborn)
        self.came_in = thing.suspect and (thing.entered or thing.passer)
        t.via_border = thing.via_border and not thing.passer
        return self.cfg.passers and thing.passer

    def _blind_on_still(self, t: Track) -> bool:
        """Whether the track is blind this frame only inside a blob standing still
        (:mod:`.blind_still`): the largest component under its window is a still object."""
        stats = self.prev_stats  # (this frame's, set as the track was stepped)
        if not t.merged or not t.ids or stats is None:
            return False
        label = max(t.ids, key=lambda i: int(stats[i, cv2.CC_STAT_AREA]))
        return merged_with_still(self.things.get(label), self.objects.cfg.rest_frames)

    def _note_drift(self, t: Track) -> None:
        """Feed the track's measured velocity over the baseline (only across unbroken
        measurements: its history is cleared at every gap) to :attr:`drift`."""
        n = self.cfg.track.baseline
        if len(t.history) <= n:
            return
        (x0, y0), (x1, y1) = t.history[0], t.history[-1]
        tc = self.cfg.track
        onset = max(tc.on * t.size, tc.min_px, tc.jitter_k * t.jitter)  # Track.classify's
        self.drift.update((x1 - x0) / n, (y1 - y0) / n, t.size, t.direction != "none", onset)
        if self.drift.unsure and not (t.merged or self.looked):
            # (only then, and seen on a blob of its own: a blind track's rest by its
            # place, drift.py; a track held inside a merged mass stands still too)
            self.drift.settle_at(list(t.recent), t.size)

    def _may_start(self, t: Track, raw: Gesture | None = None, borders: bool = True) -> bool:
        """A stroke (``raw``; None: in any direction) starts from a glove wholly in view
        (the centre of a blob the border cuts off moves as it enters or leaves, whatever
        the object does; with ``onset_border_axis`` only across a border on the
        stroke's axis) that is not a suspect object (:mod:`.objects`: in through the
        border or off a walker, and not stood still since: a hand rests between strokes,
        a walker never does). ``borders``: False skips the two border guards (a hand
        leaving the view, :mod:`.leaving`)."""
        if borders and self.cfg.onset_border and t.at_border and self._border_across(t, raw):
            return False
        if self.drift.blocked(self.cfg.onset_drift, self.cfg.onset_after_blind and not t.proven):
            return False  # crept along steadily, never at rest: not a stroke's start
        age = self.thing_age
        if not self.looked and age is not None and age < self.cfg.onset_identity:
            return False  # its blob is another object every frame or two: fragments
        if self.cfg.onset_crept and t.crept > 0:
            return False  # crept along and never stood still since (.left_view)
        if borders and self.cfg.onset_border_steady and not same_borders(t.borders):
            return False  # it came off (or onto) a border in the baseline (.left_view)
        if self.cfg.prove_from_rest:
            known = Known(
                self.hand_area is not None, self.last_hand is not None, self.seen_before is not None
            )
            if not may_prove(known, self._from_rest(t, age, born=True)):
                return False  # nothing known of the hand: a stroke from rest (.first_proof)
        if self.cfg.out_born and not may_start_out(
            self.hand_out,
            t.via_border or not self._born_since_out(age),
            self._from_rest(t, age, born=False) or self._back_inward(raw),
        ):
            return False  # the hand is out of view: this was born inside (.first_proof)
        return not (self.cfg.onset_suspect and t.suspect)

    def _hand_came_back(self, shape: tuple[int, int]) -> bool:
        """:func:`.first_proof.came_back` for any object followed now that came in through
        the border since the hand went out by it."""
        hand = self.hand_area if self.hand_area is not None else self.last_hand
        since = self.frames - self.out_at
        for th in self.things.values():
            if not th.via_border or th.entry_box is None or th.age >= since:
                continue
            entered = _window_inward(th.entry_box, shape[1], shape[0])
            v = (th.vx, th.vy)
            if came_back(self.out_dirs, entered, v, th.area, hand, self.cfg.reentry_band):
                return True
        return False

    def _born_since_out(self, age: int | None) -> bool:
        """Whether the track's object (``age`` frames old; None: not judged this frame)
        appeared after the proven hand went out of view (always without
        ``out_born_since``)."""
        if not self.cfg.out_born_since or age is None:
            return True
        return age < self.frames - self.out_at

    def _back_inward(self, raw: Gesture | None) -> bool:
        """``out_born_inward``: the stroke points into the view from the border the proven
        hand went out by (the hand raised back in, its blob broken off as it came)."""
        return self.cfg.out_born_inward and raw is not None and raw in self.out_dirs

    def _from_rest(self, t: Track, age: int | None, born: bool) -> bool:
        """:func:`.first_proof.rested`: the track saw its blob stand still since acquired,
        or its object (judged this frame) stood still ``prove_rest_within`` frames ago;
        with ``born``, its appearing counts as such a rest (it moved no longer unseen)."""
        thing = self.track_thing if age is not None else None
        since = None if thing is None else self.objects.frame - thing.last_rest
        if since is not None and born and thing is not None:
            since = min(since, thing.age + 1)
        return rested(t.saw_still, since, self.cfg.prove_rest_within)

    def _border_across(self, t: Track, raw: Gesture | None) -> bool:
        """Whether a border the track's blob touches lies across the axis of ``raw``
        (any border without ``onset_border_axis``, or for a track that is not the size
        of a proven hand remembered: a car cut off by the top border, followed with no
        hand known, made two wrong "left" commands, tuning seed 151000 clip 26)."""
        if not self.cfg.onset_border_axis or self.hand_area is None or raw is None:
            return True
        if (
            not self.cfg.size_floor * self.hand_area
            <= t.area
            <= self.cfg.teach_band[1] * self.hand_area
        ):
            return True
        axis: set[Gesture] = {"left", "right"} if raw in ("left", "right") else {"up", "down"}
        return bool(t.border_dirs & axis)

    def _isolated(self, mask: Image, t: Track, apart: bool = False) -> bool:
        """True when little glove-coloured foreground lies around the track: in a ring
        out to ``clutter_reach`` hand sizes, at most ``onset_clutter`` times its area.

        Noise fragments of a large dim mover, or a ghost left by the arm on a blue
        shirt, come in clouds of such pixels, and the centre of any one of them wanders
        with the cloud; a glove stands alone (its arm is not glove-coloured).
        """
        hh, ww = mask.shape[:2]

        def count(k: float) -> int:
            r = k * t.size
            x0, y0 = max(int(t.x - r), 0), max(int(t.y - r), 0)
            x1, y1 = min(int(t.x + r) + 1, ww), min(int(t.y + r) + 1, hh)
            return cv2.countNonZero(mask[y0:y1, x0:x1]) if x1 > x0 and y1 > y0 else 0

        ring = count(self.cfg.clutter_reach) - count(self.cfg.window)
        if ring <= self.cfg.onset_clutter * t.area:
            return True
        labels, stats = self.prev_labels, self.prev_stats
        if not (apart and self.cfg.clutter_apart) or labels is None or stats is None:
            return False
        # (only on a frame the plain count refuses: an object apart is no clutter, apart.py)
        r, w = self.cfg.clutter_reach * t.size, self.cfg.window * t.size
        ring_box = (max(int(t.x - r), 0), max(int(t.y - r), 0), int(t.x + r) + 1, int(t.y + r) + 1)
        win_box = (int(t.x - w), int(t.y - w), int(t.x + w) + 1, int(t.y + w) + 1)
        ring -= apart_pixels(labels, stats, ring_box, win_box, t.area)
        return ring <= self.cfg.onset_clutter * t.area

    def _hand_sized(self, t: Track) -> bool:
        """Whether the track is the remembered hand's size (``size_floor`` to
        ``size_confirm`` times its area): a person, a car or a fragment is not the hand."""
        k = self.cfg.size_confirm
        ref = self.hand_area
        if ref is None and self.cfg.size_seen:
            ref = self.seen_area
        if k <= 0 or ref is None:
            return True
        return self.cfg.size_floor * ref <= t.area <= k * ref

    def _follow_merged(
        self, mask: Image, motion: Image | None, comps: _Components, t: Track, half: float
    ) -> tuple[_Window | None, bool]:
        """Measure a glove merged with a blue object from its moving pixels only.

        The hand-sized window starts at the prediction and settles on the blue pixels
        that changed since the last frame. A still object contributes none of them, so
        when the merged mass outside the window does not move, the window's motion is the
        hand's and its direction is trusted; otherwise the frame stays ambiguous.
        """
        # A fragment (fingertips entering the view) merging with the rest of the hand is
        # not a distractor: only a track of the known hand's size is followed this way.
        known = self.hand_area is not None and t.area >= 0.5 * self.hand_area
        if not self.cfg.merged_follow or motion is None or not known:
            t.hold()
            return None, True
        moving = cv2.bitwise_and(mask, cv2.dilate(motion, _DILATE))
        px, py = t.predict()
        win = mean_shift(moving, px, py, half)
        if win.area < self.cfg.merged_min * t.area:
            t.hold()
            return None, True
        last = t.history[-1] if t.history else None
        t.update(win.x, win.y, t.area, size_ok=False)
        t.boxes.clear()  # its blob's box is the merged mass's, not the glove's
        if self._merged_is_still(moving, comps, win):
            t.carried = 0
            return win, False
        if last is not None and self._carries_merged(t, last, win):
            t.carried += 1  # a stroke under way, carried on (.carry)
            return win, False
        t.carried = self.cfg.merged_carry  # (no carry once the stroke was interrupted)
        return win, True

    def _carries_merged(self, t: Track, last: tuple[float, float], win: _Window) -> bool:
        """Whether the stroke under way goes on through a merged frame measured by the
        moving pixels (:mod:`.carry`, ``merged_carry``): at most that many such frames in
        a row, a proven track of the remembered hand's size not on a suspect object, the
        window's centre continuing the stroke."""
        cfg = self.cfg
        if cfg.merged_carry <= 0 or t.carried >= cfg.merged_carry or t.direction == "none":
            return False
        if self.hand_area is None or not in_band(t.area, self.hand_area, cfg.teach_band):
            return False
        return self._stroke_goes_on(t, last, (win.x, win.y))

    def _stroke_goes_on(self, t: Track, last: tuple[float, float], at: tuple[float, float]) -> bool:
        """What both carries (:mod:`.carry`) ask: a proven track not on a suspect or alien
        object, whose glove at ``at`` continues the stroke from ``last``."""
        if not t.proven or t.suspect or t.alien:
            return False
        least = self.cfg.track.off * t.size
        return continues(t.direction, last, at, least, self.cfg.track.dominance)

    def _merged_is_still(self, moving: Image, comps: _Components, win: _Window) -> bool:
        """True when the merged components outside the hand's window hardly move now and
        have mostly been blue for ``merged_age`` frames (a walker's pixels are not: a
        uniformly coloured object changes only at its edges from one frame to the next)."""
        ids = labels_in(comps.labels[win.y0 : win.y1, win.x0 : win.x1])
        st = comps.stats[ids[ids > 0]]
        if len(st) == 0:
            return False
        x0, y0 = int(st[:, 0].min()), int(st[:, 1].min())
        x1, y1 = int((st[:, 0] + st[:, 2]).max()), int((st[:, 1] + st[:, 3]).max())
        total = float(st[:, 4].sum())
        if total > self.cfg.merged_max_frac * moving.shape[0] * moving.shape[1]:
            return False  # a blue sky or wall: its edges shimmer, nothing is "still"
        out_moving = np.count_nonzero(moving[y0:y1, x0:x1]) - win.area
        out_area = max(total - win.area, 1.0)
        still = out_moving < self.cfg.merged_still * out_area
        if self.cfg.merged_age > 0 and self.blue_age is not None:
            old = self.blue_age >= self.cfg.merged_age
            n_old = np.count_nonzero(old[y0:y1, x0:x1])
            n_old -= np.count_nonzero(old[win.y0 : win.y1, win.x0 : win.x1])
            persistent = n_old >= self.cfg.merged_old * out_area
            still = still and persistent
        return bool(still)

    def _absorbed(self, comps: _Components, ids: Image, prev_ids: set[int], t: Track) -> bool:
        """True when the track's blob now covers pixels of another blob of the previous
        frame (a merge), False when it grew into pixels that were no blob (growth)."""
        prev = self.prev_labels
        if prev is None or prev.shape != comps.labels.shape or not prev_ids:
            return True  # nothing to tell growth from a merge: the safe reading
        st = comps.stats[ids]
        x0, y0 = int(st[:, 0].min()), int(st[:, 1].min())
        x1, y1 = int((st[:, 0] + st[:, 2]).max()), int((st[:, 1] + st[:, 3]).max())
        cur = _member(comps, ids, (x0, y0, x1, y1)) > 0
        old = prev[y0:y1, x0:x1][cur]
        counts = np.bincount(old, minlength=1)
        counts[0] = 0
        for i in prev_ids:
            if i < len(counts):
                counts[i] = 0
        return bool(counts.max(initial=0) >= 0.3 * t.area)

    def _follow(
        self, mask: Image, comps: _Components, t: Track, motion: Image | None = None
    ) -> tuple[_Window | None, bool]:
        """Measure the tracked glove; returns its window (None: lost) and ``ambiguous``.

        The hand's size is the area of the connected components the window settled on,
        not the mask inside the window: a window of the hand's own size cuts off finger
        tips, and a size measured that way shrinks from frame to frame.
        """
        px, py = t.predict()
        half = self.cfg.window * t.size + 0.5 * float(np.hypot(t.vx, t.vy)) + 1.0
        win = mean_shift(mask, px, py, half)
        blurred = False
        if win.area < self.cfg.min_fill * t.area:
            last = t.history[-1] if t.history else None
            centre = (win.x, win.y)
            speed = float(np.hypot(t.vx, t.vy))
            fill, fast = self.cfg.blur_fill, self.cfg.blur_speed
            if not blurred_stroke(t.direction, last, centre, win.area, t.area, fill, speed, fast):
                t.coast()
                return None, False
            blurred = True  # a stroke's motion-blurred glove (.blur): no new size from it
        ids = labels_in(comps.labels[win.y0 : win.y1, win.x0 : win.x1])
        ids = ids[ids > 0]
        area = float(comps.stats[ids, cv2.CC_STAT_AREA].sum())
        if blurred and area > self.cfg.grow * t.area:
            t.coast()  # a small mass on a big blob is no smeared glove
            return None, False
        t.border_dirs = _inward(comps.stats[ids], mask.shape[1], mask.shape[0])
        t.at_border = bool(t.border_dirs)
        if t.at_border:
            self.entry_dirs |= t.border_dirs
        grown = area > self.cfg.grow * t.area
        prev_ids, t.ids = t.ids, {int(i) for i in ids}
        if grown and not t.merged:
            t.merged = self._absorbed(comps, ids, prev_ids, t) and not self._entering(t, area)
        elif not grown:
            t.merged, t.carried = False, 0
        if t.merged:
            looked = self._follow_look(t)
            if looked is not None:
                return looked, False
            # a blue object touches the glove: do not follow the merged mass
            mwin, ambiguous = self._follow_merged(mask, motion, comps, t, half)
            return (win if mwin is None else mwin), ambiguous
        if not grown and self.was_looked and self._jumped(win, t):
            # Out of a merge the mask's nearest mass may be the object, not the glove (a
            # glove resting in front of a walker of its shade is no blob of its own):
            # the template decides, and without it the frame is ambiguous.
            looked = self._follow_look(t)
            if looked is not None:
                return looked, False
            t.hold()
            return win, True
        if grown:  # grew by itself: the hand entering the view, a fragment filling out
            k, ref = self.cfg.size_confirm, self.hand_area
            if ref is None and t.blind:
                # Acquired while every blue pixel could be glove, the track may sit on the
                # leading edge of a walker: growing with it, it would make the walker's
                # "stroke" and teach its size as the hand's. Its own settled size bounds it
                # (not a track acquired later: that is a hand filling out of the
                # background it rested into, several times its fragment).
                ref = self.seen_area
            if k > 0 and ref is not None and area > k * ref:
                if self.cfg.look_grown and t.proven and self.hand_area is not None:
                    # a proven hand grown past its size into pixels that were no blob
                    # (an uncovered still blue object not learned yet, a walker
                    # entering; not a fragment filling out: it made its stroke whole):
                    # the glove is followed by its own image when that fits distinctly
                    looked = self._follow_look(t)
                    if looked is not None:
                        t.merged = True
                        return looked, False
                t.coast()  # grown past the known hand: a person or car entering
                t.missed = self.cfg.track.max_missed + 1
                return None, False
            t.update(win.x, win.y, area, size_ok=False, adopt=True)
            t.boxes.append(_box(comps.stats[ids]))
            return win, False
        t.update(win.x, win.y, area, size_ok=not blurred)
        if len(ids):
            t.boxes.append(_box(comps.stats[ids]))
            if not blurred:
                self._remember_look(mask, comps, ids, t)
        else:
            t.boxes.clear()
        return win, False

    def _remember_look(self, mask: Image, comps: _Components, ids: Image, t: Track) -> None:
        """Keep the glove's template (:mod:`.appearance`) from a settled track on a blob of
        its own (not merged, not grown): that blob's pixels only, whatever is near it.
        Only a track that made a stroke or stands alone: a fragment of a passing car,
        acquired by mistake beside the rest of the car, had its template taken and was
        then followed by it into a stroke of the car's."""
        if not self.cfg.look or self.bgr is None or t.age < self.cfg.track.warmup:
            return
        if t.alien or not self._hand_sized(t) or not (t.proven or self._isolated(mask, t)):
            return
        box = _box(comps.stats[ids])
        x0, y0, x1, y1 = box
        own = _member(comps, ids, box)
        self.look.remember(self.bgr, own, box, (t.x, t.y), self.frames)

    def _moved_alone(self, t: Track) -> bool:
        """Whether the glove found by its template moved on its own over the baseline,
        not with the object it merged with (:func:`.appearance.moved_alone`, the ring
        from ``window`` to ``clutter_reach`` hand sizes around it). True when the frames
        do not cover the baseline."""
        n = self.cfg.track.baseline + 1
        if len(self.past) < n or len(t.history) < n:
            return True
        (then, mask), (now, _) = self.past[0], self.past[-1]
        return moved_alone(
            then,
            mask,
            now,
            t.history[0],
            t.history[-1],
            (self.cfg.window * t.size, self.cfg.clutter_reach * t.size),
            0.25 * t.area,
            self.cfg.look_rigid,
        )

    def _jumped(self, win: _Window, t: Track) -> bool:
        """Whether the window settled further than ``look_jump`` hand sizes from the
        track's prediction."""
        px, py = t.predict()
        return float(np.hypot(win.x - px, win.y - py)) > self.cfg.look_jump * t.size

    def _follow_look(self, t: Track) -> _Window | None:
        """Measure a merged glove by its template; None when it fits nowhere distinctly.

        A stroke under way when the merge began is ended there (and a new one must start
        from a slower speed): what the glove merged with may be what it was following."""
        if not self.cfg.look or self.bgr is None or t.alien or not self._hand_sized(t):
            return None
        px, py = t.predict()
        speed = float(np.hypot(t.vx, t.vy))
        m = self.look.locate(
            self.bgr, px, py, t.size, speed, self.frames, t.held, following=self.was_looked
        )
        if m is None:
            return None
        carried = not self.was_looked and t.direction != "none" and self._carries(t, m.x, m.y)
        t.update(m.x, m.y, t.area, size_ok=False)
        t.boxes.clear()  # its blob's box is the merged mass's, not the glove's
        if not self.was_looked and t.direction != "none" and not carried:
            t.direction, t.armed = "none", False
        self.looked = True
        hh, ww = self.bgr.shape[:2]
        half = self.cfg.window * t.size
        x0, y0 = max(int(m.x - half), 0), max(int(m.y - half), 0)
        x1, y1 = min(int(m.x + half) + 1, ww), min(int(m.y + half) + 1, hh)
        # the merged blob's border is the object's: the glove's own is its window's
        t.border_dirs = _window_inward((x0, y0, x1, y1), ww, hh)
        t.at_border = bool(t.border_dirs)
        return _Window(m.x, m.y, t.area, x0, y0, x1, y1)

    def _carries(self, t: Track, x: float, y: float) -> bool:
        """Whether the stroke under way goes on through the glove's first template fit
        at (x, y) (:mod:`.carry`, ``look_carry``): a proven track not on a suspect
        object, its onset measured on its own blob, the fit continuing the stroke."""
        if not self.cfg.look_carry or not t.history:
            return False
        if any(t.looks):
            return False  # the stroke was measured by the template already
        return self._stroke_goes_on(t, t.history[-1], (x, y))

    def _entering(self, t: Track, area: float) -> bool:
        """Whether a track's blob that took in other blobs is the hand coming into view:
        a fragment of the remembered hand (fingertips over the border) on a blob at the
        border, growing to no more than ``size_confirm`` times the hand.

        The fingertips of a hand raised back into view come in as several small blobs
        that join as the hand rises; taken for a merge with a distractor, the track was
        held where the first fingertip appeared and lost the hand (every such re-entry
        of the tuning clips, seeds 700/701, was missed this way or by the border rules).
        """
        ref = self.hand_area if self.hand_area is not None else self.seen_area
        if not self.cfg.enter_grow or not t.at_border or ref is None:
            return False
        k = self.cfg.size_confirm if self.cfg.size_confirm > 0 else self.cfg.grow
        return t.area < 0.5 * ref and area <= k * ref

    def _step_track(self, mask: Image, motion: Image | None) -> tuple[_Window | None, bool]:
        """Update or (re)acquire the track; returns the glove window and ``ambiguous``."""
        shape = (mask.shape[0], mask.shape[1])
        comps = _components(mask)
        blobs = self._blobs(comps, shape)
        hh, ww = shape
        t = self.track
        emerging = None
        if self.cfg.emerged_reach > 0 and t is not None:
            emerging = emerging_glove(
                t.proven, t.alien, self.was_looked, self.hand_area, t.predict(), t.size
            )
        reach, band = self.cfg.emerged_reach, self.cfg.teach_band
        self.things = self.objects.update(
            [  # (the hand's return is judged below, on these objects)
                BlobView(
                    b.label,
                    b.x,
                    b.y,
                    b.area,
                    b.x0 <= 0 or b.y0 <= 0 or b.x0 + b.w >= ww or b.y0 + b.h >= hh,
                    (b.x0, b.y0, b.x0 + b.w, b.y0 + b.h),
                    self.cfg.mover_pieces and self._in_carved(b.x, b.y),
                    is_emerged(emerging, b.x, b.y, b.area, reach, band),
                )
                for b in blobs
            ]
        )
        if self.hand_out and self.cfg.out_back and self._hand_came_back(shape):
            self.hand_out = False  # the hand is back in view (.first_proof)
        try:
            return self._track_on(mask, motion, comps, blobs, shape)
        finally:
            self.prev_labels, self.prev_stats = comps.labels, comps.stats

    def _track_on(
        self,
        mask: Image,
        motion: Image | None,
        comps: _Components,
        blobs: list[_Blob],
        shape: tuple[int, int],
    ) -> tuple[_Window | None, bool]:
        t = self.track
        self.dropped = None  # a track given up this frame (.returning)
        if t is not None:
            win, ambiguous = self._follow(mask, comps, t, motion)
            t.held = t.held + 1 if ambiguous else 0
            # an ambiguous track held for ever (acquired on a merged mass) never lets go
            lost = t.missed > self.cfg.track.max_missed or 0 < self.cfg.max_hold < t.held
            big = self.cfg.drop_big and t.area > self.cfg.max_area_frac * shape[0] * shape[1]
            lost = lost or big or self._on_passer(comps, t)
            if self.looked:
                t.challenger = 0  # found by its own image: no other blob is more the hand
            stroked = None if lost or self.looked else self._stroked_instead(blobs, t, comps, shape)
            if stroked is not None:
                self.challenger_of = None
                return self._acquire(stroked, mask, motion, comps, shape, evidence=True)
            back = None if lost or self.looked else self._returning(blobs, t, shape, motion)
            if back is not None:
                self.challenger_of = None
                return self._acquire_returned(back, mask, motion, comps, shape)
            challenged = not lost and not self.looked and self._challenged(blobs, t, shape, motion)
            if not (lost or challenged):
                return win, ambiguous
            self.track, self.dropped = None, t
            out = lost and t.proven and t.at_border
            if out and self.cfg.out_moving:
                # its last measured velocity (coasting halved the filter's every frame)
                pts = list(t.recent)[-4:] or [(t.x, t.y)]
                n = max(len(pts) - 1, 1)
                vx, vy = (pts[-1][0] - pts[0][0]) / n, (pts[-1][1] - pts[0][1]) / n
                out = went_out(t.border_dirs, vx, vy, self.cfg.track.off * t.size)
            if out and not self.hand_out:
                self.out_dirs, self.out_at = set(t.border_dirs), self.frames  # (.first_proof)
            self.hand_out = self.hand_out or out
            keep = self._resting_hand(t) or (self.cfg.hand_return_keep and t.returned)
            kept = t if challenged and self.cfg.challenge_keep and keep else None
            self.challenger_of = None
        else:
            kept, win, ambiguous = None, None, False
        if self.cfg.background and self.frames < self.cfg.bg_wait:
            return None, False  # nothing is acquired before the background is known
        stroked = self._stroked_instead(blobs, None, comps, shape)
        if stroked is not None:
            return self._acquire(stroked, mask, motion, comps, shape, evidence=True)
        back = self._returning(blobs, None, shape, motion)
        if back is not None:
            if kept is not None and keeps_track(kept.ids, back.label, kept.merged, win is not None):
                kept.challenger = 0  # the returning hand's own blob: it goes on (.challenge)
                self.track = kept
                return win, ambiguous
            return self._acquire_returned(back, mask, motion, comps, shape)
        scored = [(self._acquire_score(b, shape, motion), b) for b in blobs]
        scored = [sb for sb in scored if sb[0] > 0]
        if not scored:
            return None, False
        _, best = max(scored, key=lambda sb: sb[0])
        if kept is not None and keeps_track(kept.ids, best.label, kept.merged, win is not None):
            kept.challenger = 0  # the challenged track's own blob: it goes on (.challenge)
            self.track = kept
            return win, ambiguous
        return self._acquire(best, mask, motion, comps, shape)

    def _returning(
        self, blobs: list[_Blob], t: Track | None, shape: tuple[int, int], motion: Image | None
    ) -> _Blob | None:
        """A blob that may be the proven hand coming back into view (:mod:`.returning`)
        to track instead of ``t`` (None: no track): only when ``t`` never made a stroke,
        is in none now, holds back no re-entry and was not itself acquired this way.
        Of several, the one most like a moving hand (:meth:`_acquire_score`)."""
        hand = self.hand_area
        if hand is None and self.cfg.hand_return_last:
            hand = self.last_hand
        if not self.cfg.hand_return or hand is None:
            return None
        own: set[int] = set()
        if t is not None:
            if t.proven or t.returned or t.direction != "none" or t.deferred is not None:
                return None
            own = t.ids
        best: _Blob | None = None
        top = 0.0
        for b in blobs:
            th = self.things.get(b.label)
            if th is None or b.label in own:
                continue
            below = th.entry_box is not None and th.entry_box[3] >= shape[0]
            rc = self.cfg.hand_return_cfg
            v = (th.vx, th.vy)
            if not returning(hand, b.area, th.via_border, th.passer, th.age, below, rc, v):
                continue
            score = self._acquire_score(b, shape, motion)
            if score > top:
                best, top = b, score
        return best

    def _acquire_returned(
        self,
        best: _Blob,
        mask: Image,
        motion: Image | None,
        comps: _Components,
        shape: tuple[int, int],
    ) -> tuple[_Window | None, bool]:
        """Start the track on the returning hand (:meth:`_returning`). A track dropped
        this frame whose object (:mod:`.objects`) this very blob is hands on the stroke
        it was holding back (``hand_return_keep``): the same object rising on, its track
        restarted (a growth past the size bound, a challenge)."""
        prior, dropped = self.track_thing, self.dropped
        if self.hand_area is None and self.cfg.hand_return_last and self.last_hand is not None:
            # the proven hand back in view: its size is remembered again (.returning)
            self.hand_area, self.untracked = self.last_hand, 0
        out = self._acquire(best, mask, motion, comps, shape)
        t = self.track
        if t is None:
            return out
        t.returned = True
        same = prior is not None and self.things.get(best.label) is prior
        if self.cfg.hand_return_keep and same and dropped is not None and dropped.deferred:
            t.deferred, t.recent = dropped.deferred, dropped.recent
        return out

    def _stroked_instead(
        self, blobs: list[_Blob], t: Track | None, comps: _Components, shape: tuple[int, int]
    ) -> _Blob | None:
        """A blob whose object made a stroke lately (:mod:`.evidence`) to track instead
        of ``t`` (None: no track), when ``t``'s own object made none and it is not in a
        stroke itself; None when there is none (or ``evidence`` is off). Of several, the
        latest stroke's."""
        if not self.cfg.evidence:
            return None
        own: set[int] = set()
        arrived: int | None = None  # the returned track's object appeared then
        if t is not None:
            if t.direction != "none" or t.merged or t.missed or not t.ids:
                return None
            own = {i for i in t.ids if i < len(comps.stats)}
            if not own:
                return None
            mine = self.things.get(max(own, key=lambda i: int(comps.stats[i, cv2.CC_STAT_AREA])))
            if mine is not None and mine.ev.strokes > 0:
                return None  # the track's own object strokes: it may be the hand
            if self.cfg.evidence_fresh and t.returned and mine is not None:
                arrived = self.objects.frame - mine.age  # (.stale_evidence)
        limit = self.cfg.max_area_frac * shape[0] * shape[1]
        least = self.cfg.evidence_min_frac * shape[0] * shape[1]
        frame, ecfg = self.objects.frame, self.objects.cfg.evidence
        hand = self.hand_area
        best: _Blob | None = None
        latest = -(10**9)
        for b in blobs:
            if b.label in own or not least <= b.area <= limit:
                continue
            if hand is not None and not in_band(b.area, hand, self.cfg.teach_band):
                continue  # not the proven hand's size (the identity it keeps)
            th = self.things.get(b.label)
            if th is None or th.passer or not th.ev.recent(frame, ecfg):
                continue
            if th.entered and not th.via_border:
                continue  # it appeared off a moving object: a piece of it (objects.py)
            if self.cfg.background and th.ev.start < self.cfg.bg_static:
                continue  # it "rested" before the background was known (any blue was fg)
            if arrived is not None and before_return(th.ev.last, arrived):
                continue  # made before the returning hand came back (.stale_evidence)
            if th.ev.last > latest:
                best, latest = b, th.ev.last
        return best

    def _acquire(
        self,
        best: _Blob,
        mask: Image,
        motion: Image | None,
        comps: _Components,
        shape: tuple[int, int],
        evidence: bool = False,
    ) -> tuple[_Window | None, bool]:
        """Start the track on ``best``. ``evidence``: its object made a stroke
        (:mod:`.evidence`): with no proven hand remembered its size is the seen hand's,
        whatever the object the track sat on taught."""
        if evidence and self.hand_area is None:
            self.seen_area, self.unseen = best.area, 0
        self.track = Track(best.x, best.y, best.area, self.cfg.track)
        self.track_thing = None  # (a new track stood on no object yet)
        self.seen_before = self.seen_area
        self.drift = Drift(self.cfg.drift)
        self.track.ref = self.hand_area
        self.track.blind = self.cfg.background and self.frames < self.cfg.bg_static
        self.track.ids = {best.label}
        win = _window(mask, best.x, best.y, self.cfg.window * self.track.size + 1.0)
        if self.cfg.acquire_fragments and motion is not None:
            box = (win.x0, win.y0, win.x1, win.y1)
            pieces = moving_pieces(comps.labels, comps.stats, motion, box, best.label, 0.08)
            self.track.ids = pieces
        thing = self.things.get(best.label)
        self.track.suspect = thing is not None and thing.suspect
        self.came_in = thing is not None and thing.suspect and (thing.entered or thing.passer)
        self.track.via_border = thing is not None and thing.via_border and not thing.passer
        self.entry_dirs = _inward(comps.stats[best.label : best.label + 1], shape[1], shape[0])
        if not self.entry_dirs and self.track.via_border and self.cfg.objects_fast_reach > 0:
            # acquired in view on an object followed in from the border (.fast_match keeps
            # a fast one's identity): the border it came through (``reentry_sides``)
            entry = thing.entry_box if thing is not None else None
            self.entry_dirs = _window_inward(entry, shape[1], shape[0]) if entry else set()
        return win, False

    def _in_carved(self, x: float, y: float) -> bool:
        """Whether (x, y) lies in a box a passing object's colour was taken out of."""
        return any(x0 <= x < x1 and y0 <= y < y1 for x0, y0, x1, y1 in self.carved)

    def _without_movers(self, mask: Image, bgr: Image) -> Image:
        """The mask without a passing object's own colour (:mod:`.mover_colour`), judged
        against the remembered hand's size and the glove's template colours."""
        ref = self.hand_area if self.hand_area is not None else self.seen_area
        look = self.look
        if ref is None or look.patch is None or look.mask is None:
            return mask
        least = self.cfg.mover_colour_min * self.cfg.min_area_frac * mask.shape[0] * mask.shape[1]
        if ref < least:
            return mask  # a remembered "hand" of a few dozen px is a fragment's size
        if not look.usable(self.frames):
            return mask
        if cv2.countNonZero(mask) < self.cfg.mover_colour_cfg.big * ref:
            return mask  # no blob that big (take_out's own first test, before the gathering)
        glove = look.patch[look.mask[:, :, 0] > 0]
        return take_out(mask, bgr, ref, glove, self.cfg.mover_colour_cfg, self.carved)

    @property
    def work_width(self) -> int:
        """Width (px) of the analysis image; a wider frame is reduced to it."""
        return self.cfg.work_width

    def process(self, frame: Image, scale: float = 1.0) -> FrameResult:
        """Detect the glove in one BGR frame and classify its motion.

        ``scale``: full-resolution px per ``frame`` px (2 for a frame decoded at half
        size); the result's coordinates and area are full-resolution either way.
        """
        h, w = frame.shape[:2]
        k = w / self.cfg.work_width if w > self.cfg.work_width else 1.0
        size = (int(round(w / k)), int(round(h / k)))
        small = cv2.resize(frame, size, interpolation=cv2.INTER_AREA) if k > 1 else frame
        scale = scale * k
        seg = self.seg.segment(small)
        if self.cfg.merged_age > 0:
            if self.blue_age is None or self.blue_age.shape != seg.mask.shape:
                self.blue_age = np.zeros_like(seg.mask)
            self.blue_age = cv2.bitwise_and(cv2.add(self.blue_age, 1), seg.mask)
        mask = seg.mask
        motion = self._motion(small)
        self.colour_now, self.motion_now = seg.mask, motion  # (.moving_body)
        if self.cfg.background:
            fg = self._foreground(seg.bgr, motion, seg.mask)
            if fg is not None:
                mask = cv2.bitwise_and(mask, fg)
        self.carved = []
        if self.cfg.mover_colour:
            mask = self._without_movers(mask, seg.bgr)
        self.past.append((seg.bgr, mask))
        self.bgr, self.was_looked, self.looked = seg.bgr, self.looked, False
        win, ambiguous = self._step_track(mask, motion)
        self._freeze_window(win, ambiguous, seg.mask)
        self.background.covered.append(self.freeze)
        self.frames += 1
        t = self.track
        # (only a proven track may teach: the surroundings are counted only for one)
        alone = t is None or win is None or not t.proven or self._isolated(mask, t)
        self._remember_size(t, ambiguous, alone)
        if win is None or t is None:
            return FrameResult(mask=mask, scale=scale)
        roi = (slice(win.y0, win.y1), slice(win.x0, win.x1))
        # A stroke moves the glove's pixels; a centre that drifts while hardly a pixel
        # changes is a blob changing shape (fading into the background, a fragment).
        moved = motion is not None and bool(
            np.count_nonzero(motion[roi]) >= self.cfg.onset_motion * t.area
        )
        k = self.cfg.size_confirm
        if k > 0 and t.ref is not None and not ambiguous and not t.merged:
            # once larger than the hand remembered at its acquisition, on its own, a track
            # is not the hand for good (a person or car followed after a loss, however it
            # shrinks later)
            t.oversize = t.oversize + 1 if t.area > self.cfg.alien_size * t.ref else 0
            t.alien = t.alien or t.oversize >= self.cfg.alien_frames
        if ambiguous:
            if not (self.cfg.blind_still and self._blind_on_still(t)):
                self.drift.lost_sight()
        else:
            self._note_drift(t)
            t.crept = still_crept(t.crept, self.drift, self.cfg.onset_drift)
        raw = "none" if ambiguous else self._classify(mask, t, moved)
        if (
            raw != "none"
            and self.cfg.suspect_ends
            and ends_on_suspect(self.came_in, self.replaying)
        ):
            t.direction = raw = "none"  # its object turned suspect mid-stroke (.suspects)
        if raw != "none" and self.looked and not self._moved_alone(t):
            t.direction = raw = "none"  # moving with the object it merged with
        if t.alien or not self._hand_sized(t):
            raw = "none"  # a person or car followed after a loss: no command from it
        t.run = t.run + 1 if raw != "none" and raw == t.run_dir else int(raw != "none")
        t.run_dir = raw
        if t.run > self.cfg.stroke_max:
            # one direction for longer than any stroke: a passing person, car or bag
            t.alien, raw = True, "none"
        # proven: a stroke the debouncer would confirm, not one frame of jitter
        t.proven = t.proven or t.run >= self.cfg.prove_frames
        self.hand_out = self.hand_out and not t.proven
        if t.proven and t.proof_area is None:
            t.proof_area = t.area
        if t.proof_area is not None and t.area > self.cfg.alien_size * t.proof_area:
            # grown to several times the size it made its stroke at, slowly enough to pass
            # every per-frame bound: a walker has merged into the glove's blob
            t.alien = True
        if not ambiguous and not self.looked and self.frames % self.cfg.learn_every == 0:
            # colour narrowing (.colour): only a settled, hand-sized glove on its own teaches it
            # (followed for half a second, not cut by the border, nothing blue around it)
            settled = len(t.recent) >= 15 and not (t.alien or t.merged or t.at_border)
            trusted = self.cfg.colour_narrow and settled and not t.suspect
            trusted = trusted and self._hand_sized(t) and self._isolated(mask, t)
            self.seg.colour.learn(
                np.ascontiguousarray(seg.hsv[roi]),
                np.ascontiguousarray(mask[roi]),
                trusted=trusted,
                gains=self.seg.gains,
            )
        score = float(np.clip(cv2.mean(seg.like[roi])[0] / 200.0 + 0.3, 0.0, 1.0))
        return FrameResult(
            True,
            t.x * scale,
            t.y * scale,
            t.area * scale * scale,
            raw,
            score * (0.5 if ambiguous else 1.0),
            ambiguous,
            mask,
            scale,
        )
