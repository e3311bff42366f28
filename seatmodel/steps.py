"""The one rule that splits a time span into whole steps and a remainder.

A span (a communication step, a run, a record's sample interval) holds ``n`` whole steps of
``step`` when it is within :data:`STEP_TOLERANCE` of a step of ``n * step``, ``n`` being
``span / step`` rounded to the nearest integer (ties to even: Python's ``round`` and C's
``rint``). Otherwise it holds ``floor(span / step)`` whole steps and a remainder; a remainder
of :data:`REMAINDER_MIN` of a step or less is not stepped (the clock is set to the end of the
span instead).

The FMU's C runtime uses the same rule (``whole_steps`` in
``fmu_src/seated_human/seated_human.c``), with these constants written into its generated
``config.h``; ``tests/fmu/test_native_fmu.py`` holds the two equal on awkward spans.
"""

from __future__ import annotations

import math

__all__ = ["REMAINDER_MIN", "STEP_TOLERANCE", "whole_steps"]

STEP_TOLERANCE = 1e-9
"""A span within this fraction of a step of ``n`` whole steps is ``n`` whole steps."""

REMAINDER_MIN = 1e-6
"""A remainder of at most this fraction of a step is not stepped."""


def whole_steps(span: float, step: float) -> tuple[int, bool]:
    """``(n, whole)``: the whole steps of ``step`` in ``span`` (both s, ``step > 0``), and
    whether they fill the span (no remainder to step).

    >>> whole_steps(0.003, 0.001), whole_steps(1e-3 * (1 + 1e-12), 1e-3)
    ((3, True), (1, True))
    >>> whole_steps(0.0015, 0.001), whole_steps(0.0025, 0.001)
    ((1, False), (2, False))
    """
    ratio = span / step
    n = int(round(ratio))
    if abs(span - n * step) <= STEP_TOLERANCE * step:
        return n, True
    return int(math.floor(ratio)), False
