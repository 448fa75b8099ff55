#include "datasets/model_output_name.hpp"

#include "core/error.hpp"

namespace bws::datasets {

int find_model_output(const std::vector<std::string>& labels, std::string_view name, const std::string& path,
                      const char* noun) {
  int found = -1;
  for (size_t i = 0; i < labels.size(); ++i) {
    const std::string& l = labels[i];
    const size_t colon = l.rfind(':');
    const std::string_view bare = colon == std::string::npos ? std::string_view(l) : std::string_view(l).substr(colon + 1);
    if (bare != name) continue;
    if (found >= 0)
      throw Error(path + ": two " + noun + "s are named " + std::string(name) + " ('" +
                  labels[static_cast<size_t>(found)] + "' and '" + l + "'): more than one subject in the file");
    found = static_cast<int>(i);
  }
  return found;
}

}  // namespace bws::datasets
