#include "runtime/solver/integrator.h"

#include <stdexcept>

#include "runtime/solver/cvode_integrator.h"
#include "runtime/solver/exact_lti_integrator.h"
#include "runtime/solver/rk4_integrator.h"

namespace aeroblocks {

std::unique_ptr<ContinuousIntegrator> make_integrator(OdeSystem& system, const IntegratorSettings& settings) {
  if (settings.method == "cvode-bdf" || settings.method == "cvode-adams")
    return std::make_unique<CvodeIntegrator>(system, settings);
  if (settings.method == "rk4") return std::make_unique<Rk4Integrator>(system, settings);
  if (settings.method == "exact-lti") return std::make_unique<ExactLtiIntegrator>(system, settings, settings.tick);
  throw std::invalid_argument("unknown integration method '" + settings.method + "'");
}

}  // namespace aeroblocks
