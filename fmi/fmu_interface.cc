#include "fmi/fmu_interface.h"

#include <cstdint>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "runtime/core/errors.h"

namespace aeroblocks::fmi {

const char* causality_name(Causality c) {
  switch (c) {
    case Causality::kInput: return "input";
    case Causality::kOutput: return "output";
    case Causality::kParameter: return "parameter";
  }
  return "?";
}

void write_interface(const FmuInterface& fmu, const std::filesystem::path& path) {
  nlohmann::ordered_json j;
  j["format"] = "aeroblocks-fmu/1";
  j["model_name"] = fmu.model_name;
  j["model_identifier"] = fmu.model_identifier;
  j["guid"] = fmu.guid;
  j["diagram"] = fmu.diagram;
  j["start_time"] = fmu.start_time;
  j["stop_time"] = fmu.stop_time;
  j["step_size"] = fmu.step_size;
  j["variables"] = nlohmann::ordered_json::array();
  for (const auto& v : fmu.variables) {
    j["variables"].push_back({{"name", v.name}, {"value_reference", v.value_reference},
                              {"causality", causality_name(v.causality)}, {"block", v.block},
                              {"port", v.port}, {"index", v.index}, {"start", v.start}, {"unit", v.unit}});
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw RunError("cannot write " + path.string());
}

FmuInterface read_interface(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(ErrorLocation{path.string(), "", ""}, "cannot open the FMU's interface file");
  FmuInterface fmu;
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.value("format", "") != "aeroblocks-fmu/1")
      throw InputError(ErrorLocation{path.string(), "", "format"}, "expected \"aeroblocks-fmu/1\"");
    fmu.model_name = j.at("model_name").get<std::string>();
    fmu.model_identifier = j.at("model_identifier").get<std::string>();
    fmu.guid = j.at("guid").get<std::string>();
    fmu.diagram = j.at("diagram").get<std::string>();
    fmu.start_time = j.at("start_time").get<double>();
    fmu.stop_time = j.at("stop_time").get<double>();
    fmu.step_size = j.at("step_size").get<double>();
    for (const auto& v : j.at("variables")) {
      FmuVariable var;
      var.name = v.at("name").get<std::string>();
      var.value_reference = v.at("value_reference").get<unsigned>();
      const auto c = v.at("causality").get<std::string>();
      var.causality = c == "input" ? Causality::kInput : c == "output" ? Causality::kOutput : Causality::kParameter;
      var.block = v.at("block").get<std::string>();
      var.port = v.at("port").get<std::string>();
      var.index = v.at("index").get<int>();
      var.start = v.at("start").get<double>();
      var.unit = v.at("unit").get<std::string>();
      fmu.variables.push_back(var);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(ErrorLocation{path.string(), "", ""}, std::string("malformed FMU interface: ") + e.what());
  }
  return fmu;
}

std::string guid_of(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  // A second pass with another seed fills the 128 bits a GUID has.
  std::uint64_t g = h ^ 0x9e3779b97f4a7c15ull;
  for (unsigned char c : bytes) {
    g ^= c;
    g *= 1099511628211ull;
  }
  char text[40];
  std::snprintf(text, sizeof text, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(h >> 32),
                static_cast<unsigned>((h >> 16) & 0xffff), static_cast<unsigned>(h & 0xffff),
                static_cast<unsigned>(g >> 48), static_cast<unsigned long long>(g & 0xffffffffffffull));
  return text;
}

}  // namespace aeroblocks::fmi
