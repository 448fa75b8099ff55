#pragma once
// How a motion-capture file names a model output: Vicon Nexus writes
// "Subject:LHipAngles" (the subject's name, a colon, the output) in C3D
// files and in its text export alike, other software the bare
// "LHipAngles". Shared by c3d.hpp and nexus_export.hpp.

#include <string>
#include <string_view>
#include <vector>

namespace bws::datasets {

// Index of the label named `name`, exactly or after a "Subject:" prefix; -1
// if there is none. Throws "path: two <noun>s are named NAME ('A' and 'B'):
// more than one subject in the file" if two labels match.
int find_model_output(const std::vector<std::string>& labels, std::string_view name, const std::string& path,
                      const char* noun);

}  // namespace bws::datasets
