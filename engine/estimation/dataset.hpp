#pragma once
// Training data for the CoM-height LSTM: pairs of consecutive gait cycles of
// the non-paretic leg. Cycle k gives the inputs, cycle k+1 the targets
// (paper §II-C): at each of the 100 resampled points the input is
//   [leg length / body height, walking speed, hip flexion, knee flexion]
// and the target is the CoM (pelvis centre, mid-hip) height above the belt
// over cycle k+1, divided by body height.
//
// File format (docs/datasets.md, byte by byte): a `.bwsds` file is
//   "BWSDS\n" + uint32 version (=1) + uint32 header_bytes + header JSON
//   (provenance: generator, settings, seed, subjects) + uint64 n_pairs +
//   n_pairs fixed-size little-endian records (layout of CyclePairRecord) +
//   32-byte SHA-256 (core/sha256.hpp) of everything before it.
// All integers and floats little-endian; a record is kRecordBytes long.
//
// Errors: every refusal is a bws::Error whose message starts with the file
// name (load) or the dataset's source label (validate) and names the record
// or pair index and the field.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bws::estimation {

inline constexpr int kCyclePoints = 100;  // resampled points per cycle
inline constexpr int kInputFeatures = 4;  // leg ratio, speed, hip flexion, knee flexion

using Curve = std::array<float, kCyclePoints>;  // one cycle, 100 points

enum class SubjectProfile : uint8_t { Healthy = 0, HemiplegicIII = 1, HemiplegicIV = 2, Recorded = 3 };

struct CyclePair {
  int32_t subject = 0;        // subject id, unique within the dataset (k-fold splits by it)
  SubjectProfile profile = SubjectProfile::Healthy;
  uint8_t side = 0;           // the non-paretic side the cycles come from: 0 right, 1 left
  int32_t cycle = 0;          // index k of the input cycle on that side
  float speed_mps = 0;        // belt speed over cycle k
  float height_m = 0;         // body height
  float leg_ratio = 0;        // leg length (standing hip-joint-centre height) / body height
  float duration_s = 0;       // duration of cycle k
  float next_duration_s = 0;  // duration of cycle k+1
  std::array<float, kCyclePoints> hip_flexion_deg{};   // cycle k, non-paretic side
  std::array<float, kCyclePoints> knee_flexion_deg{};  // cycle k, non-paretic side
  std::array<float, kCyclePoints> com_next{};          // CoM height / body height over cycle k+1
};

struct Dataset {
  std::string header_json = "{}";  // provenance, copied into models trained on it
  std::vector<CyclePair> pairs;
};

inline constexpr uint32_t kDatasetVersion = 1;
inline constexpr char kDatasetMagic[] = "BWSDS\n";  // 6 bytes, no terminator in the file
inline constexpr size_t kDatasetMagicBytes = 6;
// subject i32, profile u8, side u8, reserved u16 (0), cycle i32, 5 x f32
// (speed, height, leg ratio, duration, next duration), 3 x 100 f32 (hip, knee, com_next).
inline constexpr size_t kRecordBytes = 4 + 1 + 1 + 2 + 4 + 5 * 4 + 3 * kCyclePoints * 4;

// Checks a dataset before it is saved or used for training: not empty, every
// float finite, durations > 0, speed within 0.1..3 m/s, height within
// 0.5..2.5 m, leg ratio within 0.3..0.7, side 0 or 1, profile known.
// Throws "<source>: pair <i> (subject <s>, cycle <k>): <field> <problem>".
void validate(const Dataset& d, const std::string& source = "dataset");

// Writes the .bwsds file (validates first). Same dataset -> same bytes.
void save_dataset(const std::string& path, const Dataset& d);
// Reads and checks a .bwsds file: missing, truncated (expected vs found
// bytes), bad magic, unsupported version, header not JSON, checksum mismatch,
// NaN/inf in a record (record index and field), then validate().
Dataset load_dataset(const std::string& path);
// Lower-case hex SHA-256 of the whole file's bytes (model provenance).
std::string dataset_hash(const std::string& path);

// One row per pair for notebooks (docs/datasets.md lists the columns):
// subject,profile,side,cycle,speed_mps,height_m,leg_ratio,duration_s,next_duration_s,
// hip_flexion_deg_0..99,knee_flexion_deg_0..99,com_next_0..99
void write_dataset_csv(const std::string& path, const Dataset& d);

const char* profile_name(SubjectProfile p);  // "healthy", "hemiplegic_III", "hemiplegic_IV", "recorded"

// Subject ids in ascending order.
std::vector<int32_t> dataset_subjects(const Dataset& d);
// The pairs of the given subjects, in their original order; header copied.
Dataset select_subjects(const Dataset& d, const std::vector<int32_t>& subjects);
// Subjects present in both (ascending); empty means no subject overlap,
// which every train/test split must have.
std::vector<int32_t> shared_subjects(const Dataset& a, const Dataset& b);
// Throws "<what>: subject(s) 3, 7 appear in both sets" unless disjoint.
void require_disjoint_subjects(const Dataset& a, const Dataset& b, const std::string& what);

}  // namespace bws::estimation
