// Generates a virtual cohort as a .bwsds file and prints how long it took.
//   make_cohort --out FILE [--healthy N] [--iii N] [--iv N] [--first-id N]
//               [--cycles N] [--seed N] [--threads N] [--true-angles] [--csv FILE]
// Default: the paper's training set, 11 healthy x 8 speeds x 75 pairs.
#include "core/error.hpp"
#include "datasets/cohort.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

int main(int argc, char** argv) {
  bws::datasets::CohortOptions o;
  std::string out, csv;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "make_cohort: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = val();
    else if (a == "--csv") csv = val();
    else if (a == "--healthy") o.healthy = std::stoi(val());
    else if (a == "--iii") o.lovett_iii = std::stoi(val());
    else if (a == "--iv") o.lovett_iv = std::stoi(val());
    else if (a == "--first-id") o.first_subject_id = std::stoi(val());
    else if (a == "--cycles") o.cycles_per_speed = std::stoi(val());
    else if (a == "--seed") o.seed = std::stoull(val());
    else if (a == "--threads") o.threads = std::stoi(val());
    else if (a == "--true-angles") o.true_angles = true;
    else {
      std::fprintf(stderr, "make_cohort: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (out.empty()) {
    std::fprintf(stderr, "make_cohort: --out FILE is required\n");
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const auto d = bws::datasets::make_cohort(o, [](int done, int total) {
      std::fprintf(stderr, "\r%d/%d subject-speed units", done, total);
    });
    const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bws::estimation::save_dataset(out, d);
    if (!csv.empty()) bws::estimation::write_dataset_csv(csv, d);
    std::fprintf(stderr, "\n");
    std::printf("%zu pairs, %zu subjects, %.1f s to generate (%d threads)\nsha256 %s\n%s\n", d.pairs.size(),
                bws::estimation::dataset_subjects(d).size(), gen_s, o.threads,
                bws::estimation::dataset_hash(out).c_str(), out.c_str());
  } catch (const bws::Error& e) {
    std::fprintf(stderr, "make_cohort: %s\n", e.what());
    return 1;
  }
  return 0;
}
