"""Export the linear model (and its IFF controller) as an FMI 2.0 FMU.

The FMU holds, for model exchange and co-simulation alike:

- ``modelDescription.xml``: the model's own names: every state and its derivative, each
  input (``road_front``, ``engine_force``, ...) and output (``seat_disp``, ...) with its
  unit, the IFF gain ``iff_gain`` as a tunable parameter (rad/s) when a controller is
  exported, and the truck's parameters (``k_P``, ``rear_bogie.axle1.spring.k``, ...) as
  constants: their values as exported, for the record (changing a truck parameter needs a
  new export, because the matrices are numbers, not formulas);
- ``sources/``: the generated C (:mod:`mixervib.control.fmu_source`), so that any
  platform's compiler can build it;
- ``binaries/linux64/``: that source compiled by the system's C compiler at export.

The matrices are affine in the gain (A(g) = A0 + g A1, and so B, C, D): the IFF loop's
integrator feeds back -g times its state; that is checked at export. Outputs that depend on
the rate of an input (``D_dot``: a damped tyre's force on the road's velocity) cannot be
computed from the input's value and are refused by name. At rest means what it means for
``mixervib simulate``: the displacements zero and the velocity states at -E u(t0).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from mixervib.control.fmu_source import HEADER, c_source
from mixervib.control.iff import IFFController, closed_loop
from mixervib.errors import AnalysisInputError
from mixervib.files import atomic_path
from mixervib.toolchain import c_compiler

MODEL_IDENTIFIER = "mixervib_truck"
SUBSTEP_RADIANS = 0.05
"""Co-simulation's Runge-Kutta sub-step: at most this over the fastest mode's rate."""
GAIN = "iff_gain"


@dataclass(frozen=True, eq=False)
class FmuModel:
    """What an FMU is made of: the affine matrices, the names and the numbers."""

    A0: np.ndarray
    A1: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    C0: np.ndarray
    C1: np.ndarray
    D0: np.ndarray
    D1: np.ndarray
    E: np.ndarray
    n_dof: int
    states: tuple
    inputs: tuple
    input_units: tuple
    outputs: tuple
    output_units: tuple
    has_gain: bool
    gain: float
    constants: tuple  # (name, value, unit)
    h_max_s: float
    description: str
    left_out: tuple = ()  # the outputs that need an input's rate (D_dot), not in the FMU

    @property
    def guid(self) -> str:
        digest = hashlib.sha256()
        for a in (self.A0, self.A1, self.B0, self.B1, self.C0, self.C1, self.D0, self.D1):
            digest.update(np.ascontiguousarray(a).tobytes())
        digest.update(repr((self.states, self.inputs, self.outputs, self.gain)).encode())
        h = digest.hexdigest()
        return f"{{{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"


def _selected(ss, outputs):
    """``ss`` with the outputs asked for (all by default) minus those that need u' (which
    are refused by name when asked for)."""
    names = list(ss.outputs) if outputs is None else list(outputs)
    for name in names:
        ss.output_index(name)  # an unknown name: one line with a did-you-mean
    rate = [o for o in names if np.any(ss.D_dot[ss.output_index(o)])]
    if rate and outputs is not None:
        raise AnalysisInputError(f"output {rate[0]!r} depends on the rate of an input "
                                 "(D_dot), which an FMU's inputs do not carry; accepted: "
                                 "outputs without it")
    return ss.select(outputs=[o for o in names if o not in rate])


def fmu_model(car, *, control: str = "none", gain: float = 20.0, leg: str = "seat",
              outputs=None) -> FmuModel:
    """The model of ``car`` (a HalfCar or Vehicle), open loop or with IFF on ``leg``."""
    if control not in ("none", "iff"):
        raise AnalysisInputError(f"control {control!r}; accepted: none, iff")
    plant = car.state_space()

    def system(g):
        ss = plant if control == "none" else closed_loop(plant, IFFController(g, leg=leg))
        return _selected(ss, outputs)

    s0, s1, s2 = system(0.0), system(1.0), system(2.0)
    full = plant if control == "none" else closed_loop(plant, IFFController(gain, leg=leg))
    left_out = tuple(o for o in full.outputs if o not in s0.outputs) if outputs is None else ()
    parts = {}
    for k in "ABCD":
        m0, m1, m2 = (getattr(s, k) for s in (s0, s1, s2))
        parts[k] = (m0, m1 - m0)
        if not np.allclose(m2, m0 + 2 * (m1 - m0), rtol=1e-12, atol=1e-12 * max(
                1.0, float(np.abs(m0).max(initial=0.0)))):
            raise AnalysisInputError(f"the closed loop's {k} is not affine in the gain; it "
                                     "cannot be exported with a tunable gain")
    n_dof = plant.n_dof
    E = s0.B[:n_dof]
    if np.any(parts["B"][1][:n_dof]):
        raise AnalysisInputError("the gain enters the displacements' equations; not "
                                 "exportable with the rest state used here")
    rho = float(np.max(np.abs(np.linalg.eigvals(system(gain).A))))
    constants = tuple((str(k), float(v), "") for k, v in car.parameters().items()
                      if isinstance(v, int | float) and not isinstance(v, bool)
                      and np.isfinite(v))
    label = getattr(car, "name", None) or "half-car"
    return FmuModel(*parts["A"], *parts["B"], *parts["C"], *parts["D"], E, n_dof, s0.states,
                    s0.inputs, s0.input_units, s0.outputs, s0.output_units,
                    control == "iff", float(gain) if control == "iff" else 0.0, constants,
                    SUBSTEP_RADIANS / max(rho, 1e-9),
                    f"{label}, {'IFF on the ' + leg if control == 'iff' else 'passive'}",
                    left_out)


def _variable(name, vr, causality, variability, *, start=None, unit="", derivative=None,
              initial=None, description=""):
    attrs = [f"name={quoteattr(name)}", f'valueReference="{vr}"',
             f"causality={quoteattr(causality)}", f"variability={quoteattr(variability)}"]
    if initial:
        attrs.append(f"initial={quoteattr(initial)}")
    if description:
        attrs.append(f"description={quoteattr(description)}")
    real = []
    if unit and unit != "-":
        real.append(f"unit={quoteattr(unit)}")
    if derivative is not None:
        real.append(f'derivative="{derivative}"')
    if start is not None:
        real.append(f'start="{float(start)!r}"')
    return (f"    <ScalarVariable {' '.join(attrs)}>\n      <Real {' '.join(real)}/>\n"
            "    </ScalarVariable>")


BASE_UNITS = {"m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s^2": {"m": 1, "s": -2},
              "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1}, "rad/s^2": {"rad": 1, "s": -2},
              "N": {"kg": 1, "m": 1, "s": -2}, "N m": {"kg": 1, "m": 2, "s": -2},
              "s": {"s": 1}, "1/s": {"s": -1}}
"""SI base-unit exponents of the units the models' signals use (FMI's UnitDefinitions)."""


def _units(model: FmuModel) -> str:
    used = sorted({u for u in (*model.input_units, *model.output_units) if u and u != "-"}
                  | ({"rad/s"} if model.has_gain else set()))
    rows = []
    for u in used:
        base = " ".join(f'{k}="{v}"' for k, v in BASE_UNITS.get(u, {}).items())
        rows.append(f'    <Unit name={quoteattr(u)}>' + (f"<BaseUnit {base}/>" if base else "")
                    + "</Unit>")
    return "\n".join(rows)


def model_description(model: FmuModel) -> str:
    """The FMU's modelDescription.xml (FMI 2.0)."""
    n, m, p = len(model.states), len(model.inputs), len(model.outputs)
    rows, index = [], {}  # index: value reference -> 1-based position in ModelVariables

    def add(vr, text):
        rows.append(text)
        index[vr] = len(rows)

    for i, s in enumerate(model.states):  # x.NAME: a state may share an output's name
        add(i, _variable(f"x.{s}", i, "local", "continuous", initial="calculated",
                         description="state"))
    for i, s in enumerate(model.states):
        add(n + i, _variable(f"der(x.{s})", n + i, "local", "continuous",
                             derivative=index[i], initial="calculated"))
    for j, (u, unit) in enumerate(zip(model.inputs, model.input_units, strict=True)):
        add(2 * n + j, _variable(u, 2 * n + j, "input", "continuous", start=0.0, unit=unit))
    for r, (y, unit) in enumerate(zip(model.outputs, model.output_units, strict=True)):
        add(2 * n + m + r, _variable(y, 2 * n + m + r, "output", "continuous", unit=unit,
                                     initial="calculated"))
    vr_gain = 2 * n + m + p
    if model.has_gain:
        add(vr_gain, _variable(GAIN, vr_gain, "parameter", "tunable", start=model.gain,
                               unit="rad/s", initial="exact",
                               description="IFF gain g: F_a = -g/s F"))
    for k, (name, value, unit) in enumerate(model.constants):
        add(vr_gain + 1 + k, _variable(name, vr_gain + 1 + k, "local", "constant",
                                       start=value, unit=unit, initial="exact",
                                       description="truck parameter as exported (SI)"))
    outputs = "\n".join(f'      <Unknown index="{index[2 * n + m + r]}"/>' for r in range(p))
    ders = "\n".join(f'      <Unknown index="{index[n + i]}"/>' for i in range(n))
    initial = "\n".join([f'      <Unknown index="{index[2 * n + m + r]}"/>' for r in range(p)]
                        + [f'      <Unknown index="{index[i]}"/>' for i in range(n)]
                        + [f'      <Unknown index="{index[n + i]}"/>' for i in range(n)])
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_IDENTIFIER}" guid="{model.guid}"
  description={quoteattr("mixervib linear model: " + model.description)}
  generationTool="mixervib" numberOfEventIndicators="0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" canGetAndSetFMUstate="false"
    canSerializeFMUstate="false" providesDirectionalDerivative="false">
    <SourceFiles><File name="model.c"/></SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="false" canSerializeFMUstate="false"
    providesDirectionalDerivative="false">
    <SourceFiles><File name="model.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
{_units(model)}
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="10.0" tolerance="1e-10"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{outputs}
    </Outputs>
    <Derivatives>
{ders}
    </Derivatives>
    <InitialUnknowns>
{initial}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def compiler() -> str:
    """The C compiler the binary is built with (``CC``, else cc or gcc on the path)."""
    cc, missing = c_compiler()
    if cc is None and os.environ.get("CC"):
        raise AnalysisInputError(f"{missing}; accepted: a C compiler's name or path (cc, gcc, "
                                 "clang)")
    if cc is None:
        raise AnalysisInputError("no C compiler to build the FMU's binary (set CC, or install "
                                 "gcc: make installs it); accepted: a machine with cc or gcc")
    return cc


def _build(source_dir: Path, out: Path) -> None:
    cmd = [compiler(), "-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-std=c99",
           "-o", str(out), str(source_dir / "model.c"), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:  # a bug in the generator, not the user's input
        raise RuntimeError(f"the FMU's C source did not compile: {proc.stderr.strip()[:400]}")


def write_fmu(model: FmuModel, path) -> Path:
    """The FMU file at ``path`` (atomically): description, sources, linux64 binary."""
    with tempfile.TemporaryDirectory(prefix="mixervib-fmu-") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        (src / "fmi2.h").write_text(HEADER)
        (src / "model.c").write_text(c_source(model))
        binary = Path(tmp) / f"{MODEL_IDENTIFIER}.so"
        _build(src, binary)
        with atomic_path(path) as target, zipfile.ZipFile(target, "w",
                                                           zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", model_description(model))
            z.write(src / "fmi2.h", "sources/fmi2.h")
            z.write(src / "model.c", "sources/model.c")
            z.write(binary, f"binaries/linux64/{MODEL_IDENTIFIER}.so")
    return Path(path)
