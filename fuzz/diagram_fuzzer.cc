// Harness (a): JSON text in, then what `aeroblocks validate` does with a file: bounded read,
// schema check and parse (superblocks expanded), compile (blocks built from their parameters,
// widths, rates, schedule). Bad input must end in an InputError, which names file, block and
// field (exit 2); any other exception (a JSON library message, which names neither, included),
// a crash, a hang or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "fuzz/harness_support.h"
#include "runtime/core/build_paths.h"
#include "runtime/core/errors.h"
#include "runtime/core/json_reader.h"
#include "runtime/graph/compiler.h"
#include "runtime/graph/diagram_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace aeroblocks;
  // As if the text were a file beside the shipped diagrams: relative superblock bodies
  // (library/...) and data files resolve as they do for them.
  static const std::string file = (builtin_data_dir().parent_path() / "fuzz_input.json").string();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    DiagramSpec spec = parse_diagram(parse_json_text(text, file), file);
    compile_diagram(std::move(spec));
    if (fuzz::verbose()) std::fprintf(stderr, "diagram_fuzzer: compiled\n");
  } catch (const InputError& e) {
    if (fuzz::verbose()) std::fprintf(stderr, "diagram_fuzzer: InputError: %s\n", e.what());
  } catch (const std::exception& e) {
    fuzz::reject("diagram_fuzzer", "bad input must raise InputError (exit 2), not", e.what());
  }
  return 0;
}
