"""The C source of the FMU (FMI 2.0, model exchange and co-simulation) of a linear model.

The model is x' = A(g) x + B(g) u, y = C(g) x + D(g) u, each matrix affine in the
controller's gain g (A(g) = A0 + g A1; a passive model has g = 0 and no gain). The header
declares the FMI 2.0 types and functions as the standard defines them (written from the
standard's text, not copied from an implementation); the model's numbers are written as C
literals to their last digit. Co-simulation integrates each communication step with the
classic fourth-order Runge-Kutta method on sub-steps no longer than ``H_MAX`` (chosen at
export from the spectral radius of A), the inputs held over the step.
"""

from __future__ import annotations

import numpy as np

HEADER = r"""/* FMI 2.0 types and functions, as the FMI 2.0 standard defines them. */
#ifndef MIXERVIB_FMI2_H
#define MIXERVIB_FMI2_H
#include <stddef.h>
typedef void* fmi2Component;
typedef void* fmi2ComponentEnvironment;
typedef void* fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char* fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime,
               fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef void* (*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void*);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
  const fmi2CallbackLogger logger;
  const fmi2CallbackAllocateMemory allocateMemory;
  const fmi2CallbackFreeMemory freeMemory;
  const fmi2StepFinished stepFinished;
  const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
  fmi2Boolean newDiscreteStatesNeeded;
  fmi2Boolean terminateSimulation;
  fmi2Boolean nominalsOfContinuousStatesChanged;
  fmi2Boolean valuesOfContinuousStatesChanged;
  fmi2Boolean nextEventTimeDefined;
  fmi2Real nextEventTime;
} fmi2EventInfo;
#if defined(_WIN32)
#define FMI2_EXPORT __declspec(dllexport)
#else
#define FMI2_EXPORT __attribute__((visibility("default")))
#endif
#endif
"""

BODY = r"""
#include <stdlib.h>
#include <string.h>
#include "fmi2.h"

typedef struct {
  double x[NX > 0 ? NX : 1], u[NU > 0 ? NU : 1], g, t;
  int cs;
  const fmi2CallbackFunctions* cb;
} Model;

static double mat(const double* M0, const double* M1, double g, int k) {
  return M0[k] + g * M1[k];
}

static void derivatives(const Model* m, const double* x, double* dx) {
  for (int i = 0; i < NX; i++) {
    double s = 0.0;
    for (int j = 0; j < NX; j++) s += mat(A0, A1, m->g, i * NX + j) * x[j];
    for (int j = 0; j < NU; j++) s += mat(B0, B1, m->g, i * NU + j) * m->u[j];
    dx[i] = s;
  }
}

static double output(const Model* m, int r) {
  double s = 0.0;
  for (int j = 0; j < NX; j++) s += mat(C0, C1, m->g, r * NX + j) * m->x[j];
  for (int j = 0; j < NU; j++) s += mat(D0, D1, m->g, r * NU + j) * m->u[j];
  return s;
}

static int get_real(Model* m, fmi2ValueReference vr, double* v) {
  if (vr < NX) { *v = m->x[vr]; return 0; }
  if (vr < 2 * NX) { double dx[NX > 0 ? NX : 1]; derivatives(m, m->x, dx); *v = dx[vr - NX];
                     return 0; }
  if (vr < VR_OUT) { *v = m->u[vr - VR_IN]; return 0; }
  if (vr < VR_GAIN) { *v = output(m, (int)(vr - VR_OUT)); return 0; }
  if (vr == VR_GAIN) { *v = m->g; return 0; }
  if (vr < VR_END) { *v = CONSTANTS[vr - VR_GAIN - 1]; return 0; }
  return 1;
}

static int set_real(Model* m, fmi2ValueReference vr, double v) {
  if (vr >= VR_IN && vr < VR_OUT) { m->u[vr - VR_IN] = v; return 0; }
  if (vr == VR_GAIN && HAS_GAIN) { m->g = v; return 0; }
  if (vr < NX) { m->x[vr] = v; return 0; }
  return 1;
}

FMI2_EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char* fmi2GetVersion(void) { return "2.0"; }
FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                           const fmi2String cats[]) { return fmi2OK; }

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String location,
                                          const fmi2CallbackFunctions* cb,
                                          fmi2Boolean visible, fmi2Boolean logging) {
  if (!guid || strcmp(guid, GUID) != 0) return NULL;
  Model* m = (Model*)calloc(1, sizeof(Model));
  if (!m) return NULL;
  m->g = GAIN_START;
  m->cs = type == fmi2CoSimulation;
  m->cb = cb;
  return m;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined,
                                           fmi2Real tol, fmi2Real t0, fmi2Boolean stop_defined,
                                           fmi2Real t1) {
  ((Model*)c)->t = t0;
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  /* at rest: the displacements zero, the velocity states v - E u(t0) with v = 0 */
  Model* m = (Model*)c;
  for (int i = 0; i < NX; i++) m->x[i] = 0.0;
  for (int i = 0; i < NDOF; i++)
    for (int j = 0; j < NU; j++) m->x[NDOF + i] -= E[i * NU + j] * m->u[j];
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  Model* m = (Model*)c;
  memset(m->x, 0, sizeof(m->x));
  memset(m->u, 0, sizeof(m->u));
  m->g = GAIN_START;
  m->t = 0.0;
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   fmi2Real v[]) {
  for (size_t k = 0; k < n; k++) if (get_real((Model*)c, vr[k], &v[k])) return fmi2Error;
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real v[]) {
  for (size_t k = 0; k < n; k++) if (set_real((Model*)c, vr[k], v[k])) return fmi2Error;
  return fmi2OK;
}
#define NO_VALUES return n ? fmi2Error : fmi2OK
FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, fmi2Integer v[]) { NO_VALUES; }
FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, fmi2Boolean v[]) { NO_VALUES; }
FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t n, fmi2String v[]) { NO_VALUES; }
FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, const fmi2Integer v[]) { NO_VALUES; }
FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, const fmi2Boolean v[]) { NO_VALUES; }
FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t n, const fmi2String v[]) { NO_VALUES; }
FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* s) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* s) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s,
                                                  size_t* n) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[],
                                             size_t n) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                               fmi2FMUstate* s) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
    const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz,
    const fmi2Real du[], fmi2Real dz[]) { return fmi2Error; }

/* model exchange */
FMI2_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* e) {
  memset(e, 0, sizeof(*e));
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set,
                                                   fmi2Boolean* enter_event,
                                                   fmi2Boolean* terminate) {
  *enter_event = fmi2False;
  *terminate = fmi2False;
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
  ((Model*)c)->t = t;
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
  if (n != NX) return fmi2Error;
  memcpy(((Model*)c)->x, x, n * sizeof(double));
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
  if (n != NX) return fmi2Error;
  derivatives((Model*)c, ((Model*)c)->x, dx);
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
  return n ? fmi2Error : fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  if (n != NX) return fmi2Error;
  memcpy(x, ((Model*)c)->x, n * sizeof(double));
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                                         size_t n) {
  for (size_t i = 0; i < n; i++) x[i] = 1.0;
  return fmi2OK;
}

/* co-simulation: RK4 on sub-steps of at most H_MAX s, the inputs held */
FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
    const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real v[]) {
  return fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
    const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real v[]) {
  return fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noset) {
  Model* m = (Model*)c;
  if (h < 0.0) return fmi2Error;
  int steps = (int)(h / H_MAX) + 1;
  double dt = h / steps, k1[NX > 0 ? NX : 1], k2[NX > 0 ? NX : 1], k3[NX > 0 ? NX : 1],
         k4[NX > 0 ? NX : 1], y[NX > 0 ? NX : 1];
  for (int s = 0; s < steps; s++) {
    derivatives(m, m->x, k1);
    for (int i = 0; i < NX; i++) y[i] = m->x[i] + 0.5 * dt * k1[i];
    derivatives(m, y, k2);
    for (int i = 0; i < NX; i++) y[i] = m->x[i] + 0.5 * dt * k2[i];
    derivatives(m, y, k3);
    for (int i = 0; i < NX; i++) y[i] = m->x[i] + dt * k3[i];
    derivatives(m, y, k4);
    for (int i = 0; i < NX; i++) m->x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  m->t = t + h;
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s,
                                     fmi2Status* v) { return fmi2Discard; }
FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                         fmi2Real* v) {
  if (s == fmi2LastSuccessfulTime) { *v = ((Model*)c)->t; return fmi2OK; }
  return fmi2Discard;
}
FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer* v) { return fmi2Discard; }
FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean* v) { return fmi2Discard; }
FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String* v) { return fmi2Discard; }
"""


def _array(name: str, a: np.ndarray) -> str:
    flat = np.asarray(a, dtype=float).ravel()
    if flat.size == 0:
        flat = np.zeros(1)
    body = ",\n  ".join(", ".join(repr(float(v)) for v in flat[k:k + 6])
                        for k in range(0, flat.size, 6))
    return f"static const double {name}[{flat.size}] = {{\n  {body}\n}};\n"


def c_source(model) -> str:
    """The FMU's ``model.c`` for an :class:`~mixervib.control.fmu.FmuModel`."""
    n, m = model.A0.shape[0], model.B0.shape[1]
    p = model.C0.shape[0]
    vr_in = 2 * n
    defines = {"NX": n, "NU": m, "NDOF": model.n_dof, "VR_IN": vr_in, "VR_OUT": vr_in + m,
               "VR_GAIN": vr_in + m + p, "VR_END": vr_in + m + p + 1 + len(model.constants),
               "HAS_GAIN": int(model.has_gain), "GAIN_START": repr(float(model.gain)),
               "H_MAX": repr(float(model.h_max_s))}
    lines = ["/* Generated by mixervib (mixervib.control.fmu): " + model.description + " */",
             *(f"#define {k} {v}" for k, v in defines.items()),
             f'#define GUID "{model.guid}"']
    arrays = [_array(k, getattr(model, k)) for k in ("A0", "A1", "B0", "B1", "C0", "C1",
                                                     "D0", "D1", "E")]
    arrays.append(_array("CONSTANTS", np.array([v for _, v, _ in model.constants])))
    return "\n".join(lines) + "\n" + "".join(arrays) + BODY
