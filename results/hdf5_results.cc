#include "results/hdf5_results.h"

#include <hdf5.h>

#include <unistd.h>

#include "runtime/core/errors.h"

namespace aeroblocks::results {

namespace fs = std::filesystem;

namespace {

// Owns one HDF5 identifier (file, group, dataset, space, type, attribute).
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

void check(herr_t status, const std::string& what, const fs::path& path) {
  if (status < 0) throw RunError("cannot write " + path.string() + ": HDF5 failed to " + what);
}

void write_strings(hid_t object, const char* name, const std::vector<std::string>& values, const fs::path& path) {
  std::vector<const char*> pointers;
  for (const auto& v : values) pointers.push_back(v.c_str());
  const hsize_t n = values.size();
  Handle space(n == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle type = string_type();
  Handle attr(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) check(-1, std::string("create attribute ") + name, path);
  if (n > 0) check(H5Awrite(attr, type, pointers.data()), std::string("write attribute ") + name, path);
}

void write_string(hid_t object, const char* name, const std::string& value, const fs::path& path) {
  const char* p = value.c_str();
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle type = string_type();
  Handle attr(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) check(-1, std::string("create attribute ") + name, path);
  check(H5Awrite(attr, type, &p), std::string("write attribute ") + name, path);
}

void write_long(hid_t object, const char* name, long long value, const fs::path& path) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(object, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) check(-1, std::string("create attribute ") + name, path);
  check(H5Awrite(attr, H5T_NATIVE_LLONG, &value), std::string("write attribute ") + name, path);
}

std::string link_name(std::string name) {
  for (auto& c : name)
    if (c == '/') c = '|';
  return name == "." ? "|." : name;
}

[[noreturn]] void bad(const fs::path& path, const std::string& object, const std::string& what) {
  throw InputError(ErrorLocation{path.string(), "", object}, what);
}

std::vector<std::string> read_strings(hid_t object, const char* name, const fs::path& path) {
  if (H5Aexists(object, name) <= 0) bad(path, name, "missing attribute");
  Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  Handle space(H5Aget_space(attr), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (H5Sget_simple_extent_type(space) == H5S_NULL || n <= 0) return {};
  Handle type = string_type();
  std::vector<char*> pointers(static_cast<std::size_t>(n), nullptr);
  if (H5Aread(attr, type, pointers.data()) < 0) bad(path, name, "not a string attribute");
  std::vector<std::string> out;
  for (char* p : pointers) out.emplace_back(p ? p : "");
  H5Dvlen_reclaim(type, space, H5P_DEFAULT, pointers.data());
  return out;
}

long long read_long(hid_t object, const char* name, const fs::path& path) {
  if (H5Aexists(object, name) <= 0) bad(path, name, "missing attribute");
  Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  long long v = 0;
  if (H5Aread(attr, H5T_NATIVE_LLONG, &v) < 0) bad(path, name, "not an integer attribute");
  return v;
}

}  // namespace

void write_hdf5(const SimulationResult& result, const RunContext& context, const fs::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as statuses, not printed
  const fs::path partial = path.string() + ".partial";
  {
    Handle file(H5Fcreate(partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw RunError("cannot write " + path.string());
    write_string(file, "program", context.program, path);
    write_string(file, "diagram", context.diagram, path);
    write_string(file, "diagram_fnv1a64", context.diagram_hash, path);
    write_strings(file, "overrides", context.overrides, path);
    write_string(file, "solver", result.stats.method, path);
    write_long(file, "ok", result.ok ? 1 : 0, path);
    write_string(file, "error", result.error, path);
    write_long(file, "rows", static_cast<long long>(result.rows()), path);
    write_strings(file, "columns", result.columns, path);
    Handle group(H5Gcreate2(file, "signals", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.ok()) check(-1, "create /signals", path);
    const std::size_t rows = result.rows(), width = result.columns.size();
    std::vector<double> column(rows);
    const hsize_t n = rows;
    for (std::size_t c = 0; c < width; ++c) {
      for (std::size_t r = 0; r < rows; ++r) column[r] = result.data[r * width + c];
      Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
      const std::string name = link_name(result.columns[c]);
      Handle set(H5Dcreate2(group, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
      if (!set.ok()) check(-1, "create /signals/" + name, path);
      if (rows > 0) check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, column.data()), "write /signals/" + name, path);
      write_string(set, "unit", c < result.units.size() ? result.units[c] : "", path);
    }
  }
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw RunError("cannot write " + path.string());
  }
}

SimulationResult read_hdf5(const fs::path& path, RunContext* context) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) bad(path, "", "not an HDF5 file");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) bad(path, "", "cannot open");
  SimulationResult r;
  r.columns = read_strings(file, "columns", path);
  const long long rows = read_long(file, "rows", path);
  r.ok = read_long(file, "ok", path) != 0;
  r.error = read_strings(file, "error", path).at(0);
  r.stats.method = read_strings(file, "solver", path).at(0);
  if (context) {
    context->program = read_strings(file, "program", path).at(0);
    context->diagram = read_strings(file, "diagram", path).at(0);
    context->diagram_hash = read_strings(file, "diagram_fnv1a64", path).at(0);
    context->overrides = read_strings(file, "overrides", path);
  }
  const std::size_t width = r.columns.size();
  r.data.assign(static_cast<std::size_t>(rows) * width, 0.0);
  std::vector<double> column(static_cast<std::size_t>(rows));
  for (std::size_t c = 0; c < width; ++c) {
    const std::string name = "signals/" + link_name(r.columns[c]);
    Handle set(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.ok()) bad(path, "/" + name, "missing dataset");
    Handle space(H5Dget_space(set), H5Sclose);
    if (H5Sget_simple_extent_npoints(space) != rows) bad(path, "/" + name, "expected " + std::to_string(rows) + " values");
    if (rows > 0 && H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, column.data()) < 0)
      bad(path, "/" + name, "cannot read");
    for (long long k = 0; k < rows; ++k) r.data[static_cast<std::size_t>(k) * width + c] = column[static_cast<std::size_t>(k)];
    r.units.push_back(read_strings(set, "unit", path).at(0));
  }
  return r;
}

}  // namespace aeroblocks::results
