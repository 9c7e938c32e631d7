"""The comfort analyses' choices and ranges, import-free: the command line builds its
options from them without importing the analyses (:mod:`mixervib.comfort.ride`,
:mod:`mixervib.comfort.shock`), which import scipy's signal processing."""

from __future__ import annotations

CONTROLS = ("none", "iff", "skyhook")
METHODS = ("spectral", "time")
GD_N0_RANGE = (1.0e-9, 1.0)  # m^3: ISO 8608's classes span 16e-6 (A) to 0.26 (H)

EVENTS = {"pothole": "pothole", "hump": "hump", "kerb": "road-step"}
"""The shock events and the road signal each is (:mod:`mixervib.excitation.events`)."""
HEIGHT_MAX_M = {"pothole": 0.3, "hump": 0.25, "kerb": 0.3}  # the largest of each, m
