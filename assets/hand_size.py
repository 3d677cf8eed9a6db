"""Hand size presets, the one source of hand scale for fingering, posing and the rig.

A preset is a span: the largest thumb-to-little-finger stretch, in centimetres. Means
measured on pianists: about 20.3 cm for women and 22.9 cm for men (Boyle, Boyle and
Booker, "Pianist hand spans: gender and ethnic differences and implications for piano
playing", 2015). The reference hand (scale 1.0) is the medium one; every length and
every span table is multiplied by ``scale``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..score.errors import OptionsError

if TYPE_CHECKING:
    from .measured_hand import MeasuredHand

REFERENCE_SPAN_CM = 21.5
MIN_SPAN_CM, MAX_SPAN_CM = 14.0, 30.0  # beyond the adult range of the survey above


@dataclass(frozen=True)
class HandSize:
    """``measured``: a character's own hand (its bases and segment lengths,
    ``assets.measured_hand``), None for the reference proportions scaled to the span."""

    span_cm: float
    measured: MeasuredHand | None = None

    @property
    def scale(self) -> float:
        return self.span_cm / REFERENCE_SPAN_CM


PRESETS = {"S": HandSize(19.5), "M": HandSize(REFERENCE_SPAN_CM), "L": HandSize(23.5)}


def hand_size(spec="M") -> HandSize:
    """'S', 'M', 'L', a span in cm (number or numeric string), or a HandSize."""
    if isinstance(spec, HandSize):
        return spec
    if isinstance(spec, str) and spec.upper() in PRESETS:
        return PRESETS[spec.upper()]
    try:
        span = float(spec)
    except (TypeError, ValueError):
        raise OptionsError(f"hand size must be S, M, L or a span in cm, not {spec!r}") from None
    if not MIN_SPAN_CM <= span <= MAX_SPAN_CM:
        raise OptionsError(f"hand span {span} cm is outside the human range {MIN_SPAN_CM:g}-{MAX_SPAN_CM:g} cm")
    return HandSize(span)
