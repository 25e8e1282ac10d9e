"""Entity paths of a trial recording (one place; the blueprint and the loggers use these).

They follow the data flow, perception -> plan -> execution -> refinement::

    camera/image, camera/contours, camera/ngons    the picture and what perception made of it
    camera/face_pairs                               the target's faces, the chosen pair highlighted
    camera/fingers/planned_approach                 pads where the plan opens them (open_to)
    camera/fingers/planned_grip                     pads where the close monitor expects them
    camera/fingers/actual_grip                      pads at the encoders' pose and final opening
    camera/legend                                   every layer's colour and name
    readings/mm/**, readings/force/**               the trial's readings, one plot per unit
    readings/run/<signal>                           every trial's readings as time series (sim_time)
    proof/explanation(_text), proof/tuning(_text)   proofs as graphs and as text
    quality/<parameter>/**                          one plot per parameter of the theory
    metrics/success|failure|success_rate            the learning curve
    metrics/tuning/<parameter>/<direction>          a marker at each tuning
    hand_eye/dx_mm, hand_eye/dy_mm                  the workcell's learned camera-to-arm offset
    log                                             one line per trial

Per-trial entities are logged (or cleared) at every trial, so nothing shown is stale.
"""

from __future__ import annotations

__all__ = [
    "CAMERA", "IMAGE", "CONTOURS", "NGONS", "FACE_PAIRS", "PLANNED_APPROACH", "PLANNED_GRIP",
    "ACTUAL_GRIP", "CAMERA_LEGEND", "READINGS_MM", "READINGS_FORCE", "READINGS_RUN",
    "EXPLANATION_GRAPH", "EXPLANATION_TEXT", "TUNING_GRAPH", "TUNING_TEXT", "QUALITY",
    "METRICS", "SUCCESS", "FAILURE", "SUCCESS_RATE", "HAND_EYE", "LOG", "quality", "tuning_marker",
    "readings_plot",
]

CAMERA = "/camera"
IMAGE = "/camera/image"
CONTOURS = "/camera/contours"
NGONS = "/camera/ngons"
FACE_PAIRS = "/camera/face_pairs"
PLANNED_APPROACH = "/camera/fingers/planned_approach"
PLANNED_GRIP = "/camera/fingers/planned_grip"
ACTUAL_GRIP = "/camera/fingers/actual_grip"
CAMERA_LEGEND = "/camera/legend"
READINGS_MM = "/readings/mm"
READINGS_FORCE = "/readings/force"
READINGS_RUN = "/readings/run"
EXPLANATION_GRAPH = "/proof/explanation"
EXPLANATION_TEXT = "/proof/explanation_text"
TUNING_GRAPH = "/proof/tuning"
TUNING_TEXT = "/proof/tuning_text"
QUALITY = "/quality"
METRICS = "/metrics"
SUCCESS = "/metrics/success"
FAILURE = "/metrics/failure"
SUCCESS_RATE = "/metrics/success_rate"
HAND_EYE = "/hand_eye"
LOG = "/log"


def quality(parameter: str) -> str:
    """The plot of one parameter's quality function.

    >>> quality("opening_width")
    '/quality/opening_width'
    """
    return f"{QUALITY}/{parameter}"


def tuning_marker(parameter: str, direction: str) -> str:
    """The success plot's series of tunings of one parameter in one direction."""
    return f"{METRICS}/tuning/{parameter}/{direction}"


def readings_plot(unit: str) -> str:
    """The readings plot of one unit (``mm`` or ``force``)."""
    return f"/readings/{unit}"
