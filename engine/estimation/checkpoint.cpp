// Resumable training checkpoints: the model-file container (model_file.hpp)
// with magic "BWSCKPT\n"; JSON holds the options, split, counters and history
// (doubles printed round-trip exact by nlohmann), the payload holds
// params | opt_m | opt_v | best_params as float32, then the model's linear
// skip path (fixed during training) when it has one.
#include "core/error.hpp"
#include "estimation/model_file.hpp"
#include "estimation/train_state.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace bws::estimation {

void save_checkpoint(const TrainState& s, const std::string& path) {
  const auto& o = s.options;
  nlohmann::json j;
  j["architecture"] = {o.arch.inputs, o.arch.layers, o.arch.units, o.arch.outputs, o.arch.steps};
  j["options"] = {{"optimiser", o.optimiser == Optimiser::Adam ? "adam" : "sgd"},
                  {"learning_rate", o.learning_rate}, {"momentum", o.momentum},
                  {"weight_decay", o.weight_decay}, {"adam", {o.adam_beta1, o.adam_beta2, o.adam_eps}},
                  {"batch", o.batch}, {"epochs", o.epochs}, {"patience", o.patience},
                  {"init_sd", o.init_sd}, {"seed", o.seed}, {"dataset_hash", o.dataset_hash},
                  {"linear_skip", o.linear_skip}, {"skip_ridge", o.skip_ridge}};
  j["normalisation"] = {s.model.in_mean, s.model.in_sd, s.model.out_mean, s.model.out_sd};
  j["speed_range"] = {s.model.speed_min_mps, s.model.speed_max_mps};
  j["train_idx"] = s.train_idx;
  j["val_idx"] = s.val_idx;
  j["dataset_pairs"] = s.dataset_pairs;
  j["epoch"] = s.epoch;
  j["batch_pos"] = s.batch_pos;
  j["step"] = s.step;
  j["loss_sum"] = s.loss_sum;
  j["best"] = {s.have_best, s.best_val, s.best_epoch, s.bad_epochs};
  nlohmann::json h = nlohmann::json::array();
  for (const auto& e : s.history)
    h.push_back({e.epoch, e.train_loss, std::isnan(e.val_rmse_mm) ? -1.0 : e.val_rmse_mm, e.elapsed_s});
  j["history"] = h;
  std::vector<float> payload;
  for (const auto* v : {&s.model.params, &s.opt_m, &s.opt_v, &s.best_params}) payload.insert(payload.end(), v->begin(), v->end());
  append_skip(s.model.skip, payload);  // empty without a skip path
  write_container(path, kCheckpointMagic, j.dump(), payload);
}

TrainState load_checkpoint(const std::string& path) {
  Container c = read_container(path, kCheckpointMagic, "checkpoint");
  TrainState s;
  try {
    const auto j = nlohmann::json::parse(c.json);
    auto& o = s.options;
    const auto& a = j.at("architecture");
    o.arch = {a.at(0).get<int>(), a.at(1).get<int>(), a.at(2).get<int>(), a.at(3).get<int>(), a.at(4).get<int>()};
    const auto& op = j.at("options");
    o.optimiser = op.at("optimiser").get<std::string>() == "adam" ? Optimiser::Adam : Optimiser::Sgd;
    o.learning_rate = op.at("learning_rate").get<float>();
    o.momentum = op.at("momentum").get<float>();
    o.weight_decay = op.at("weight_decay").get<float>();
    o.adam_beta1 = op.at("adam").at(0).get<float>();
    o.adam_beta2 = op.at("adam").at(1).get<float>();
    o.adam_eps = op.at("adam").at(2).get<float>();
    o.batch = op.at("batch").get<int>();
    o.epochs = op.at("epochs").get<int>();
    o.patience = op.at("patience").get<int>();
    o.init_sd = op.at("init_sd").get<float>();
    o.seed = op.at("seed").get<uint64_t>();
    o.dataset_hash = op.at("dataset_hash").get<std::string>();
    o.linear_skip = op.value("linear_skip", false);  // absent in version 1 checkpoints
    o.skip_ridge = op.value("skip_ridge", kSkipDefaultRidge);
    s.model = LstmModel::zeros(o.arch);
    const auto& nz = j.at("normalisation");
    s.model.in_mean = nz.at(0).get<std::vector<float>>();
    s.model.in_sd = nz.at(1).get<std::vector<float>>();
    s.model.out_mean = nz.at(2).get<std::vector<float>>();
    s.model.out_sd = nz.at(3).get<std::vector<float>>();
    s.model.speed_min_mps = j.at("speed_range").at(0).get<float>();
    s.model.speed_max_mps = j.at("speed_range").at(1).get<float>();
    s.train_idx = j.at("train_idx").get<std::vector<size_t>>();
    s.val_idx = j.at("val_idx").get<std::vector<size_t>>();
    s.dataset_pairs = j.at("dataset_pairs").get<uint64_t>();
    s.epoch = j.at("epoch").get<int>();
    s.batch_pos = j.at("batch_pos").get<size_t>();
    s.step = j.at("step").get<uint64_t>();
    s.loss_sum = j.at("loss_sum").get<double>();
    const auto& b = j.at("best");
    s.have_best = b.at(0).get<bool>();
    s.best_val = b.at(1).get<double>();
    s.best_epoch = b.at(2).get<int>();
    s.bad_epochs = b.at(3).get<int>();
    for (const auto& e : j.at("history")) {
      EpochProgress p;
      p.epoch = e.at(0).get<int>();
      p.epochs = o.epochs;
      p.train_loss = e.at(1).get<double>();
      const double v = e.at(2).get<double>();
      p.val_rmse_mm = v < 0 ? std::nan("") : v;
      p.elapsed_s = e.at(3).get<double>();
      s.history.push_back(p);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error("checkpoint " + path + ": bad header: " + e.what());
  }
  const size_t n = param_layout(s.options.arch).total;
  const size_t skip_floats = s.options.linear_skip ? skip_payload_floats(s.options.arch.steps) : 0;
  if (c.payload.size() != 4 * n + skip_floats)
    throw Error("checkpoint " + path + ": payload has " + std::to_string(c.payload.size()) + " floats, expected " +
                std::to_string(4 * n + skip_floats));
  size_t at = 0;
  auto take = [&](size_t k) {
    std::vector<float> v(c.payload.begin() + static_cast<long>(at), c.payload.begin() + static_cast<long>(at + k));
    at += k;
    return v;
  };
  s.model.params = take(n);
  s.opt_m = take(n);
  s.opt_v = take(n);
  s.best_params = take(n);
  if (s.options.linear_skip) s.model.skip = read_skip(c.payload, at, s.options.arch.steps);
  s.model.validate("checkpoint " + path);
  return s;
}

}  // namespace bws::estimation
