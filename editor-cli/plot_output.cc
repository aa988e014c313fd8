#include "editor-cli/plot_output.h"

#include <iostream>

#include "runtime/core/errors.h"

namespace aeroblocks::cli {

bool write_plot(const std::function<plot::Figure()>& make_figure, const std::filesystem::path& path, bool requested,
                bool quiet) {
  std::string error;
  try {
    plot::render(make_figure(), path);
    if (!quiet) std::cout << "wrote " << path.string() << "\n";
    return true;
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (requested) throw RunError("plot: " + error);
  if (!quiet) std::cerr << "note: no plot (" << error << "; --no-plot skips it)\n";
  return false;
}

}  // namespace aeroblocks::cli
