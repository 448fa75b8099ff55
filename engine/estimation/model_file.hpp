#pragma once
// Model files (.bwsm) and the container they share with training checkpoints.
//
// Container, byte by byte (all integers little-endian):
//   8  magic            "BWSLSTM\n" (model) or "BWSCKPT\n" (checkpoint)
//   4  uint32 version   1, or 2 for a model with a linear skip path (its
//                        floats follow the parameters; docs/estimation.md)
//   4  uint32 json_len
//   json_len  UTF-8 JSON header (self-describing: architecture, normalisation,
//             provenance; docs/estimation.md "Model file")
//   8  uint64 n_floats
//   4*n_floats float32 payload (model: the flat parameter vector)
//   32 SHA-256 (core/sha256.hpp) of every byte before it
// Files are written to PATH.tmp and renamed, so a reader never sees half a file.

#include "estimation/model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace bws::estimation {

// Versions this build reads; a writer uses the lowest that holds its content,
// so a model without a skip path stays readable by older builds.
inline constexpr uint32_t kModelFileVersionOldest = 1;
inline constexpr uint32_t kModelFileVersion = 2;
inline constexpr char kModelMagic[] = "BWSLSTM\n";
inline constexpr char kCheckpointMagic[] = "BWSCKPT\n";

struct Container {
  uint32_t version = kModelFileVersion;
  std::string json;
  std::vector<float> payload;
};
// `what` names the kind of file in errors ("model file", "checkpoint").
void write_container(const std::string& path, const char* magic, const std::string& json,
                     const std::vector<float>& payload, uint32_t version = kModelFileVersion);
Container read_container(const std::string& path, const char* magic, const char* what);

// The linear skip path in a payload (models and checkpoints alike):
// feature_mean, feature_sd, weights, intercept, in that order.
size_t skip_payload_floats(int steps);  // the block's size for a model of `steps` points
void append_skip(const LinearSkip& skip, std::vector<float>& payload);
// Reads the block at payload[at..]; the caller has checked the size.
LinearSkip read_skip(const std::vector<float>& payload, size_t at, int steps);

// Writes the model; refuses (bws::Error) a model that does not validate.
void save_model(const LstmModel& m, const std::string& path);
// Reads and checks a model. required_inputs > 0: refuse a model whose input
// size differs (the engine needs kInputFeatures = 4).
LstmModel load_model(const std::string& path, int required_inputs = 4);

}  // namespace bws::estimation
