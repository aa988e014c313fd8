// The plot that goes with a command's CSV: results come out as a CSV and a plot.
#pragma once

#include <filesystem>
#include <functional>

#include "plot/plot.h"

namespace aeroblocks::cli {

// Renders the figure that `make_figure` builds to `path`. When the user named the file
// (`requested`), failing to draw is a RunError; otherwise the reason is a note on stderr (unless
// quiet) and the command goes on. Prints "wrote PATH" unless quiet. Returns whether it was written.
bool write_plot(const std::function<plot::Figure()>& make_figure, const std::filesystem::path& path, bool requested,
                bool quiet);

}  // namespace aeroblocks::cli
