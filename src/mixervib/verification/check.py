"""One row of the verification table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Check:
    """One verification: the largest relative error of the computed values against the
    reference; ``computed`` is the value (or the first of the values) mixervib gives."""

    name: str
    reference: str
    error: float
    tolerance: float
    computed: float | str = ""

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)


def _rel(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))
