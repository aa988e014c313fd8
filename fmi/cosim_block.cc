#include "fmi/cosim_block.h"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "blocks/discrete/discrete_sample_time.h"
#include "runtime/core/number_text.h"

namespace aeroblocks::fmi {

namespace {

void log_message(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                 fmi2String message, ...) {
  char text[2048];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  if (env && status >= fmi2Warning) static_cast<FmiCosimBlock*>(env)->logged(text);
}

const char* status_name(int s) {
  static const char* names[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
  return s >= 0 && s <= 5 ? names[s] : "an unknown status";
}

}  // namespace

BlockSchema FmiCosimBlock::schema() {
  BlockSchema s;
  s.type = "fmi.cosim";
  s.summary = "an FMI 2.0 co-simulation FMU stepped with fmi2DoStep at the block's sample time";
  s.description =
      "Loads an FMU (a .fmu archive: modelDescription.xml, binaries/linux64/<modelIdentifier>.so). At each "
      "hit t_k: outputs the FMU's outputs at t_k (held until the next hit), sets the FMU inputs named in "
      "`inputs` to u(t_k) and calls fmi2DoStep(t_k, period), whose outputs are those of the next hit. "
      "A discrete block with no direct feedthrough: an output of the FMU that depends directly on its "
      "input is seen one period late. The FMU's time starts at the block's offset. An FMU that is not FMI 2.0 "
      "co-simulation, lacks functions or has a bad model description is refused (exit 2); a failing "
      "fmi2DoStep ends the run (exit 1, the rows so far kept).";
  s.params = {string_param("fmu", "path of the .fmu file (relative to the diagram)"),
              json_param("inputs", "FMU input variable names, in the order of the elements of u") |
                  with_default(nlohmann::json::array()),
              json_param("outputs", "FMU output variable names, in the order of the elements of y"),
              json_param("parameters", "{\"name\": value}: FMU parameters set before initialization") |
                  with_default(nlohmann::json::object())};
  s.inputs = {{"u", "the FMU's inputs; width = length of inputs (no port when inputs is empty)"}};
  s.outputs = {{"y", "the FMU's outputs; width = length of outputs"}};
  s.sample_time = "discrete: needs sample_time (the communication step)";
  s.example_params = {{"fmu", "plant.fmu"}, {"inputs", {"u.y"}}, {"outputs", {"plant.y"}}};
  return s;
}

FmiCosimBlock::FmiCosimBlock(const BlockConfig& config) : Block("fmi.cosim") {
  const auto& p = config.params;
  id_ = config.id;
  file_ = p.environment().file;
  const SampleTime st = blocks::require_discrete_sample_time(config, "fmi.cosim");
  declare_sample_time(st);
  period_ = st.period;
  offset_ = st.offset;
  fmu_path_ = p.resolve_data_file("fmu", p.string("fmu")).string();
  fmu_ = std::make_unique<LoadedFmu>(fmu_path_, ErrorLocation{file_, id_, "fmu"});
  const auto& md = fmu_->description();

  auto names = [&](const std::string& field) {
    const auto& j = p.json_value(field);
    std::vector<std::string> out;
    if (!j.is_array()) p.fail(field, "expected a list of FMU variable names");
    for (const auto& v : j) {
      if (!v.is_string()) p.fail(field, "expected a list of FMU variable names, got " + v.dump());
      out.push_back(v.get<std::string>());
    }
    return out;
  };
  auto variable = [&](const std::string& field, const std::string& name, const char* causality) {
    const ModelVariable* v = md.find(name);
    if (!v) {
      std::vector<std::string> candidates;
      for (const auto& m : md.variables)
        if (m.causality == causality) candidates.push_back(m.name);
      p.fail(field, fmu_path_ + " has no variable '" + name + "'" + did_you_mean(name, candidates));
    }
    if (v->causality != causality)
      p.fail(field, "FMU variable '" + name + "' is a " + v->causality + ", expected a " + causality);
    if (!v->is_real) p.fail(field, "FMU variable '" + name + "' is not a Real (fmi.cosim exchanges Reals)");
    return v->value_reference;
  };
  for (const auto& n : names("inputs")) input_refs_.push_back(variable("inputs", n, "input"));
  for (const auto& n : names("outputs")) output_refs_.push_back(variable("outputs", n, "output"));
  if (output_refs_.empty()) p.fail("outputs", "expected at least one FMU output variable");
  const auto& params = p.json_value("parameters");
  if (!params.is_object()) p.fail("parameters", "expected {\"name\": number, ...}");
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!it->is_number()) p.fail("parameters." + it.key(), "expected a number");
    parameter_refs_.push_back(variable("parameters." + it.key(), it.key(), "parameter"));
    parameter_values_.push_back(it->get<double>());
  }
  if (!input_refs_.empty()) declare_input("u", static_cast<int>(input_refs_.size()));
  const int ny = static_cast<int>(output_refs_.size());
  declare_output("y", ny, Feedthrough::kNone);
  // The outputs of the step taken at the last hit: shown from the next hit on (a discrete
  // block's outputs at a hit come from its state before the hit).
  declare_discrete_state(std::vector<double>(ny, 0.0));
  initial_outputs_.assign(ny, 0.0);
}

FmiCosimBlock::~FmiCosimBlock() { release(); }

void FmiCosimBlock::release() {
  if (instance_) {
    fmu_->functions().FreeInstance(instance_);
    instance_ = nullptr;
  }
}

void FmiCosimBlock::fail(const std::string& function, int status) const {
  throw RunError("block '" + id_ + "' (fmi.cosim, " + fmu_path_ + "): " + function + " returned " + status_name(status) +
                 (last_message_.empty() ? "" : ": " + last_message_));
}

void FmiCosimBlock::initialize() {
  release();
  const auto& f = fmu_->functions();
  callbacks_.reset(new fmi2CallbackFunctions{&log_message, &std::calloc, &std::free, nullptr, this});
  const std::string uri = fmu_->resource_uri();
  instance_ = f.Instantiate(id_.c_str(), fmi2CoSimulation, fmu_->description().guid.c_str(), uri.c_str(),
                            callbacks_.get(), fmi2False, fmi2False);
  if (!instance_) fail("fmi2Instantiate", fmi2Error);
  int s = f.SetupExperiment(instance_, fmi2False, 0.0, offset_, fmi2False, 0.0);
  if (s > fmi2Warning) fail("fmi2SetupExperiment", s);
  if ((s = f.EnterInitializationMode(instance_)) > fmi2Warning) fail("fmi2EnterInitializationMode", s);
  if (!parameter_refs_.empty() &&
      (s = f.SetReal(instance_, parameter_refs_.data(), parameter_refs_.size(), parameter_values_.data())) > fmi2Warning)
    fail("fmi2SetReal (parameters)", s);
  if ((s = f.ExitInitializationMode(instance_)) > fmi2Warning) fail("fmi2ExitInitializationMode", s);
  if ((s = f.GetReal(instance_, output_refs_.data(), output_refs_.size(), initial_outputs_.data())) > fmi2Warning)
    fail("fmi2GetReal", s);
}

void FmiCosimBlock::initial_state(std::span<double> x0, std::span<double> xd0, std::span<int> modes0) const {
  for (std::size_t i = 0; i < initial_outputs_.size(); ++i) xd0[i] = initial_outputs_[i];
}

void FmiCosimBlock::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ctx.xd[i];
}

void FmiCosimBlock::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  const std::size_t ny = output_refs_.size();
  const auto& f = fmu_->functions();
  int s;
  if (!input_refs_.empty() && (s = f.SetReal(instance_, input_refs_.data(), input_refs_.size(), ctx.u[0])) > fmi2Warning)
    fail("fmi2SetReal at t = " + significant(ctx.t, 10) + " s", s);
  if ((s = f.DoStep(instance_, ctx.t, period_, fmi2True)) > fmi2Warning)
    fail("fmi2DoStep at t = " + significant(ctx.t, 10) + " s", s);
  if ((s = f.GetReal(instance_, output_refs_.data(), ny, xd_next.data())) > fmi2Warning)
    fail("fmi2GetReal at t = " + significant(ctx.t + period_, 10) + " s", s);
}

void FmiCosimBlock::finish() {
  if (!instance_) return;
  const int s = fmu_->functions().Terminate(instance_);
  release();
  if (s > fmi2Warning) fail("fmi2Terminate", s);
}

AEROBLOCKS_REGISTER_BLOCK(FmiCosimBlock);

}  // namespace aeroblocks::fmi
