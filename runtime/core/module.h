// Optional modules: the parts of aeroblocks that need a heavy library (pagmo2 for the genetic
// algorithm, Qt 6 for plots) are shared libraries opened with dlopen the first time they are
// needed, so that every other command starts without loading those libraries (pagmo's static
// initializers alone cost about 60 ms per process start, Qt's about 20 ms, against a few ms
// for a whole small simulation).
//
// A module is lib<name>.so in AEROBLOCKS_MODULE_DIR (environment variable) if set, else in
// modules/ beside the running executable, else in the build's module folder (build/modules). It exports extern "C" entry points; the types they
// pass are this project's C++ types, so a module must come from the same build.
#pragma once

#include <string>

namespace aeroblocks {

// The address of `symbol` in module `name` (opened once and kept open), or nullptr with the
// reason (module not built, not found, symbol missing) in why_not. Thread safe.
void* find_module_symbol(const std::string& name, const char* symbol, std::string* why_not);

}  // namespace aeroblocks
