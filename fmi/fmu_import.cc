#include "fmi/fmu_import.h"

#include <dlfcn.h>
#include <stdlib.h>

#include <fstream>
#include <sstream>

#include <pugixml.hpp>
#include <zip.h>

namespace aeroblocks::fmi {

namespace fs = std::filesystem;

const ModelVariable* ModelDescription::find(const std::string& name) const {
  for (const auto& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

ModelDescription parse_model_description(const std::string& xml, const ErrorLocation& where) {
  auto fail = [&](const std::string& what) -> void { throw InputError(where, "modelDescription.xml: " + what); };
  pugi::xml_document doc;
  const auto parsed = doc.load_buffer(xml.data(), xml.size());
  if (!parsed) fail(std::string("not well-formed XML (") + parsed.description() + " at byte " + std::to_string(parsed.offset) + ")");
  const auto root = doc.child("fmiModelDescription");
  if (!root) fail("the root element is not fmiModelDescription");
  ModelDescription md;
  md.fmi_version = root.attribute("fmiVersion").as_string();
  if (md.fmi_version != "2.0") fail("fmiVersion is \"" + md.fmi_version + "\", expected \"2.0\" (FMI 2.0)");
  md.model_name = root.attribute("modelName").as_string();
  md.guid = root.attribute("guid").as_string();
  if (md.guid.empty()) fail("no guid");
  const auto cs = root.child("CoSimulation");
  if (!cs) fail(root.child("ModelExchange") ? "a Model Exchange FMU (no CoSimulation element): fmi.cosim needs a co-simulation FMU"
                                            : "no CoSimulation element");
  md.model_identifier = cs.attribute("modelIdentifier").as_string();
  if (md.model_identifier.empty()) fail("CoSimulation has no modelIdentifier");
  if (const auto ex = root.child("DefaultExperiment"); ex && ex.attribute("stepSize"))
    md.default_step = ex.attribute("stepSize").as_double();
  int position = 0;
  for (const auto sv : root.child("ModelVariables").children("ScalarVariable")) {
    ++position;
    ModelVariable v;
    v.name = sv.attribute("name").as_string();
    if (v.name.empty() || !sv.attribute("valueReference"))
      fail("ScalarVariable " + std::to_string(position) + " has no name or valueReference");
    v.value_reference = sv.attribute("valueReference").as_uint();
    if (sv.attribute("causality")) v.causality = sv.attribute("causality").as_string();
    if (sv.attribute("variability")) v.variability = sv.attribute("variability").as_string();
    if (const auto real = sv.child("Real")) {
      v.is_real = true;
      if (real.attribute("start")) v.start = real.attribute("start").as_double();
    }
    md.variables.push_back(v);
  }
  return md;
}

namespace {

void unzip(const fs::path& archive, const fs::path& into, const ErrorLocation& where) {
  int err = 0;
  zip_t* za = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  if (!za) {
    zip_error_t e;
    zip_error_init_with_code(&e, err);
    const std::string what = zip_error_strerror(&e);
    zip_error_fini(&e);
    throw InputError(where, "cannot open " + archive.string() + " as a zip archive: " + what);
  }
  const zip_int64_t n = zip_get_num_entries(za, 0);
  std::vector<char> buffer(1 << 16);
  for (zip_int64_t i = 0; i < n; ++i) {
    const std::string name = zip_get_name(za, i, 0);
    const fs::path rel = fs::path(name).lexically_normal();
    if (rel.is_absolute() || (!rel.empty() && *rel.begin() == "..")) {
      zip_close(za);
      throw InputError(where, archive.string() + ": entry '" + name + "' points outside the archive");
    }
    if (!name.empty() && name.back() == '/') {
      fs::create_directories(into / rel);
      continue;
    }
    fs::create_directories((into / rel).parent_path());
    zip_file_t* zf = zip_fopen_index(za, i, 0);
    if (!zf) {
      zip_close(za);
      throw InputError(where, archive.string() + ": cannot read entry '" + name + "'");
    }
    std::ofstream out(into / rel, std::ios::binary);
    zip_int64_t got;
    while ((got = zip_fread(zf, buffer.data(), buffer.size())) > 0) out.write(buffer.data(), got);
    zip_fclose(zf);
    if (got < 0 || !out) {
      zip_close(za);
      throw InputError(where, archive.string() + ": cannot unpack entry '" + name + "'");
    }
  }
  zip_discard(za);
}

}  // namespace

LoadedFmu::LoadedFmu(const fs::path& fmu, const ErrorLocation& where) {
  std::string templ = (fs::temp_directory_path() / "aeroblocks-fmu-XXXXXX").string();
  if (!mkdtemp(templ.data())) throw RunError("cannot create a temporary folder for " + fmu.string());
  folder_ = templ;
  try {
    unzip(fmu, folder_, where);
    std::ifstream in(folder_ / "modelDescription.xml", std::ios::binary);
    if (!in) throw InputError(where, fmu.string() + " has no modelDescription.xml");
    std::ostringstream xml;
    xml << in.rdbuf();
    const ErrorLocation md_where{where.file, where.block, where.field};
    try {
      description_ = parse_model_description(xml.str(), where);
    } catch (const InputError& e) {
      throw InputError(where, fmu.string() + ": " + e.bare_message());
    }
    const fs::path so = folder_ / "binaries" / "linux64" / (description_.model_identifier + ".so");
    if (!fs::is_regular_file(so))
      throw InputError(where, fmu.string() + " has no binaries/linux64/" + description_.model_identifier + ".so (the modelIdentifier's library for this platform)");
    library_ = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library_) throw InputError(where, fmu.string() + ": cannot load its library: " + dlerror());
    std::string missing;
    auto find = [&](auto*& slot, const char* name) {
      slot = reinterpret_cast<std::remove_reference_t<decltype(slot)>>(dlsym(library_, name));
      if (!slot) missing += (missing.empty() ? "" : ", ") + std::string(name);
    };
    find(functions_.GetTypesPlatform, "fmi2GetTypesPlatform");
    find(functions_.GetVersion, "fmi2GetVersion");
    find(functions_.SetDebugLogging, "fmi2SetDebugLogging");
    find(functions_.Instantiate, "fmi2Instantiate");
    find(functions_.FreeInstance, "fmi2FreeInstance");
    find(functions_.SetupExperiment, "fmi2SetupExperiment");
    find(functions_.EnterInitializationMode, "fmi2EnterInitializationMode");
    find(functions_.ExitInitializationMode, "fmi2ExitInitializationMode");
    find(functions_.Terminate, "fmi2Terminate");
    find(functions_.Reset, "fmi2Reset");
    find(functions_.GetReal, "fmi2GetReal");
    find(functions_.SetReal, "fmi2SetReal");
    find(functions_.DoStep, "fmi2DoStep");
    find(functions_.CancelStep, "fmi2CancelStep");
    if (!missing.empty()) throw InputError(where, fmu.string() + ": its library lacks FMI 2.0 functions: " + missing);
    const std::string version = functions_.GetVersion();
    if (version != "2.0") throw InputError(where, fmu.string() + ": fmi2GetVersion() returns \"" + version + "\", expected \"2.0\"");
    const std::string platform = functions_.GetTypesPlatform();
    if (platform != "default") throw InputError(where, fmu.string() + ": fmi2GetTypesPlatform() returns \"" + platform + "\", expected \"default\"");
  } catch (...) {
    if (library_) dlclose(library_);
    std::error_code ec;
    fs::remove_all(folder_, ec);
    throw;
  }
}

LoadedFmu::~LoadedFmu() {
  if (library_) dlclose(library_);
  std::error_code ec;
  fs::remove_all(folder_, ec);
}

std::string LoadedFmu::resource_uri() const { return "file://" + (folder_ / "resources").string(); }

}  // namespace aeroblocks::fmi
