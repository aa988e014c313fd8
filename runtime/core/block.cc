#include "runtime/core/block.h"

#include <algorithm>
#include <numeric>

namespace aeroblocks {

void Block::initial_state(std::span<double> x0, std::span<double> xd0, std::span<int> modes0) const {
  std::copy(x0_.begin(), x0_.end(), x0.begin());
  std::copy(xd0_.begin(), xd0_.end(), xd0.begin());
  std::copy(modes0_.begin(), modes0_.end(), modes0.begin());
}

bool Block::can_run_remotely(std::string* why) const {
  if (num_continuous_states() > 0) {
    if (why) *why = "it has continuous states, which are integrated by the diagram's solver";
    return false;
  }
  if (num_zero_crossings() > 0) {
    if (why) *why = "it has zero-crossing surfaces, located by the diagram's solver";
    return false;
  }
  return true;
}

int Block::input_index(const std::string& name) const {
  for (std::size_t i = 0; i < inputs_.size(); ++i)
    if (inputs_[i].name == name) return static_cast<int>(i);
  return -1;
}

int Block::output_index(const std::string& name) const {
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Block::output_depends_on(int output, int input) const {
  const auto& ft = outputs_[output].feedthrough;
  return std::find(ft.begin(), ft.end(), input) != ft.end();
}

int Block::declare_input(std::string name, int width) {
  inputs_.push_back({std::move(name), width});
  return static_cast<int>(inputs_.size()) - 1;
}

int Block::declare_output(std::string name, int width, Feedthrough feedthrough) {
  std::vector<int> all;
  // kAll means every input declared so far: declare inputs first.
  if (feedthrough == Feedthrough::kAll) {
    all.resize(inputs_.size());
    std::iota(all.begin(), all.end(), 0);
  }
  return declare_output(std::move(name), width, std::move(all));
}

int Block::declare_output(std::string name, int width, std::vector<int> feedthrough_inputs) {
  outputs_.push_back({std::move(name), width, std::move(feedthrough_inputs), {}});
  return static_cast<int>(outputs_.size()) - 1;
}

}  // namespace aeroblocks
