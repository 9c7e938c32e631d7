"""A design study read from TOML: what to vary, how to sample it, what to record.

::

    [study]
    preset = "typical"            # or: params = "truck.toml" (beside the study file)
    load_cases = ["empty", "full"]
    chunk_size = 200              # cases per unit of work, or "auto" (a second's work)
    seed = 1

    [sampling]                    # for the distributions (grids and lists are crossed)
    method = "lhs"                # lhs | random
    n = 20

    [parameters]
    k_P = { grid = [40e3, 120e3], num = 5 }             # linear; spacing = "log" too
    c_P = { values = [300.0, 900.0, 2000.0] }
    iff_gain = { grid = [0.0, 40.0], num = 5 }          # rad/s, 0 = passive seat
    m_V = { distribution = "uniform", relative = 0.2 }  # +-20 % of the truck's value
    k_F = { distribution = "normal", mean = 4e5, std = 4e4, low = 2e5, high = 6e5 }

    [analyses]
    metrics = ["modes", "transmissibility", "iff", "ride"]

    [ride]
    road_class = "D"
    speed_kmh = 60.0
    exposure_h = 8.0

    [[constraints]]
    metric = "seat_rel_disp_rms_m"
    max = 0.01

Cases are the Cartesian product of the grids and lists, the load cases and the ``n``
joint samples of the distributions (the same samples for every design point: common
random numbers, so designs are compared on the same trucks). A distribution's sample
(``relative`` or absolute) is applied after the load case. Everything is checked
before any case is evaluated; each problem is one line naming the entry.
"""

from __future__ import annotations

from mixervib.study.catalogue import (
    CONTROL_PARAMETERS,
    DISTRIBUTIONS,
    METRIC_COLUMNS,
    METRIC_GROUPS,
    MODE_COLUMNS,
    ROAD_CLASSES,
    SAMPLING,
)
from mixervib.study.model import Constraint, Distribution, Grid, Study, StudyError
from mixervib.study.parser import parse_study, read_study

__all__ = ["CONTROL_PARAMETERS", "DISTRIBUTIONS", "METRIC_COLUMNS", "METRIC_GROUPS",
           "MODE_COLUMNS", "ROAD_CLASSES", "SAMPLING", "Constraint", "Distribution", "Grid",
           "Study", "StudyError", "parse_study", "read_study"]
