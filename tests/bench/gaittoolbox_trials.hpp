#pragma once
// The gaittoolbox trials under a real-data folder (../shared/data/real): each
// trial of every subfolder named gaittoolbox-* (kinematics/readers.hpp
// find_gaittoolbox_trial). The evaluation programs run on each, so other
// subjects or trials in the same layout are evaluated as S02 is.

#include "kinematics/readers.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace bws::bench {

inline std::vector<kinematics::GaittoolboxTrial> gaittoolbox_trials(const std::string& real_data_dir) {
  std::vector<std::string> folders;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(real_data_dir, ec))
    if (e.is_directory() && e.path().filename().string().rfind("gaittoolbox-", 0) == 0) folders.push_back(e.path().string());
  std::sort(folders.begin(), folders.end());
  std::vector<kinematics::GaittoolboxTrial> trials;
  for (const std::string& f : folders)
    for (const std::string& name : kinematics::gaittoolbox_trial_names(f)) trials.push_back(kinematics::find_gaittoolbox_trial(f, name));
  if (trials.empty()) std::printf("skipped: no gaittoolbox-* folder with a trial in %s\n", real_data_dir.c_str());
  return trials;
}

}  // namespace bws::bench
