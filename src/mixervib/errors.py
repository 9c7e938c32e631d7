"""Exceptions raised for a user's mistakes, and the did-you-mean that goes with them.

Every error names the culprit, its value and what is accepted, in one line, so
the command line can print it as it is and exit with status 2.
"""


import difflib


def suggest(name: str, options) -> str:
    """' (did you mean X?)' for the nearest valid name, or '' when none is near.

    >>> suggest("seat_dsp", ["seat_disp", "seat_acc"])
    ' (did you mean seat_disp?)'
    >>> suggest("xyz", ["seat_disp"])
    ''
    """
    options = [str(o) for o in options]
    close = difflib.get_close_matches(str(name), options, n=1, cutoff=0.6)
    if not close:
        lower = {o.lower(): o for o in options}
        if str(name).lower() in lower:
            close = [lower[str(name).lower()]]
    return f" (did you mean {close[0]}?)" if close else ""


class MixervibError(ValueError):
    """Base class of the errors a user can cause; always a one-line message."""


class ParameterError(MixervibError):
    """A model parameter is missing, unknown, of the wrong type or out of range."""


class SignalNameError(MixervibError):
    """An input or output name that the model does not have."""


class AnalysisInputError(MixervibError):
    """An analysis option (frequency grid, time step, amplitude, ...) is not acceptable."""


def lookup(kind: str, name, names) -> int:
    """The index of ``name`` in ``names``, or one :class:`SignalNameError` line with the
    nearest name (every name lookup of the results goes through here)."""
    names = list(names)
    if name not in names:
        raise SignalNameError(f"{kind} {name!r} is unknown{suggest(name, names)}; accepted: "
                              f"{', '.join(map(str, names))}")
    return names.index(name)


class ImplausibleParameterWarning(UserWarning):
    """A legal parameter set that no real truck is likely to have."""


class MeasurementWarning(UserWarning):
    """A measured record that can be analysed but may mislead (a clipped channel, a record
    too short for a statistic)."""
