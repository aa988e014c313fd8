// A hand-written FMU library that breaks the standard on purpose, for the import tests:
// built as fmi_stub_failing (fmi2DoStep fails from t >= 0.5 s with a logged message) and
// fmi_stub_missing (no fmi2DoStep at all). Its one output is the FMU's time.
#include "fmi/fmi2_api.h"

#define EXPORT extern "C" __attribute__((visibility("default")))

namespace {
struct Stub {
  fmi2CallbackFunctions callbacks;
  double time = 0.0;
};
}  // namespace

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component, fmi2Boolean, size_t, const fmi2String[]) { return fmi2OK; }
EXPORT fmi2Component fmi2Instantiate(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions* f,
                                     fmi2Boolean, fmi2Boolean) {
  return new Stub{*f, 0.0};
}
EXPORT void fmi2FreeInstance(fmi2Component c) { delete static_cast<Stub*>(c); }
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real start, fmi2Boolean, fmi2Real) {
  static_cast<Stub*>(c)->time = start;
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component) { return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component) { return fmi2OK; }
EXPORT fmi2Status fmi2Terminate(fmi2Component) { return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component) { return fmi2OK; }
EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2Real v[]) {
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<Stub*>(c)->time;
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]) { return fmi2OK; }
#ifndef STUB_OMIT_DO_STEP
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  auto* s = static_cast<Stub*>(c);
  if (t >= 0.5 - 1e-12) {
    s->callbacks.logger(s->callbacks.componentEnvironment, "stub", fmi2Error, "logStatusError",
                        "the stub's solver diverged at t = %g s", t);
    return fmi2Error;
  }
  s->time = t + h;
  return fmi2OK;
}
#endif
EXPORT fmi2Status fmi2CancelStep(fmi2Component) { return fmi2Error; }
