// bws adapt: correct a model's output offset (or offset curve) for one subject
// from a few of their recorded cycle pairs (estimation/adaptation.hpp).
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/sha256.hpp"
#include "estimation/adaptation.hpp"
#include "estimation/dataset.hpp"
#include "estimation/model_file.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace bws::app {

int cmd_adapt(const std::vector<std::string>& argv) {
  const Args args("adapt",
                  "Adapts a CoM-height model to a subject: the mean residual of the model on DATASET (cycle\n"
                  "pairs of that subject with a reference CoM height, e.g. from `bws dataset from-kinematics`)\n"
                  "is added to its output, as one offset or as an offset per point of the cycle. The LSTM's\n"
                  "weights are not changed. The adaptation, its source and the base model's SHA-256 are\n"
                  "recorded in the new model's provenance. Score it on other cycles than DATASET's.",
                  {
                      {"out", "ADAPTED.bwsm", "model file to write (required)", ""},
                      {"mode", "NAME", "offset (one number) | curve (one per point of the cycle)", "offset"},
                  },
                  {"MODEL", "DATASET"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("adapt: --out ADAPTED.bwsm is required");
  const std::string mode_name = args.str("mode");
  estimation::AdaptMode mode;
  if (mode_name == "offset") mode = estimation::AdaptMode::Offset;
  else if (mode_name == "curve") mode = estimation::AdaptMode::Curve;
  else throw UsageError("adapt: --mode must be offset or curve, got '" + mode_name + "'");
  const std::string& model_path = args.positional(0);
  const std::string& data_path = args.positional(1);
  const estimation::LstmModel model = estimation::load_model(model_path);
  const estimation::Dataset d = estimation::load_dataset(data_path);
  estimation::Adaptation a = estimation::adapt(model, d.pairs, mode, data_path);
  nlohmann::json prov = nlohmann::json::parse(a.model.provenance_json);
  auto& last = prov["adaptations"].back();
  last["base_model_sha256"] = file_sha256_hex(model_path);
  last["dataset_sha256"] = estimation::dataset_hash(data_path);
  a.model.provenance_json = prov.dump();
  estimation::save_model(a.model, args.str("out"));
  std::printf("adapted on %zu pairs (%s): mean correction %+.1f mm; RMSE on those pairs %.2f -> %.2f mm "
              "(in-sample: score on other cycles)\n%s\n",
              a.pairs, mode_name.c_str(), a.offset_mm, a.rmse_before_mm, a.rmse_after_mm, args.str("out").c_str());
  return 0;
}

}  // namespace bws::app
