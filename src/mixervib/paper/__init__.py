"""The paper: its numbers (:mod:`~mixervib.paper.targets`, import-free), its Fig. 5
(:mod:`~mixervib.paper.fig5`) and the calibration of the ``paper`` preset to its modes
(:mod:`~mixervib.paper.calibrate`, ``mixervib calibrate``)."""

from mixervib.paper.targets import (
    PAPER_ACTIVE_SETTLING_S,
    PAPER_FIG5_PEAKS_RAD_S,
    PAPER_GAIN,
    PAPER_MODES_RAD_S,
    PAPER_REDUCTION_DB,
    PAPER_SETTLING_S,
)

__all__ = ["PAPER_ACTIVE_SETTLING_S", "PAPER_FIG5_PEAKS_RAD_S", "PAPER_GAIN",
           "PAPER_MODES_RAD_S", "PAPER_REDUCTION_DB", "PAPER_SETTLING_S", "Fig5Result",
           "paper_fig5"]


def __getattr__(name: str):
    """Fig. 5 on first use: its analysis (the IFF loop, the FRF) stays off the import path
    of the paper's numbers, which the command line's options read."""
    if name in ("Fig5Result", "paper_fig5"):
        from mixervib.paper import fig5

        return getattr(fig5, name)
    raise AttributeError(f"module 'mixervib.paper' has no attribute {name!r}")
