#pragma once
// The subject file: who walks in a session, as a pseudonym and the few body
// measures the engine needs (harness and lift set-up, the virtual walker).
// JSON, format "bws-subject-1"; protocols/subjects/ holds examples, e.g.
//   {"format": "bws-subject-1", "pseudonym": "SIM-HEMI-01", "height_m": 1.70,
//    "leg_length_m": 0.90, "mass_kg": 70, "paretic_side": "right", "lovett": "III"}
//
// A subject file travels with session data, so it must never identify a
// person: the pseudonym is a code ([A-Za-z0-9_-]{1,32}), and a name with a
// space in it cannot get through.

#include "core/types.hpp"

#include <optional>
#include <string>

namespace bws {

inline constexpr const char* kSubjectFormat = "bws-subject-1";

struct SubjectFile {
  std::string source;          // file it came from
  std::string pseudonym;
  double height_m = 0;         // 1.2 .. 2.2
  double leg_length_m = 0;     // 0.4 .. 1.3, below height_m
  double mass_kg = 0;          // 30 .. 200
  std::optional<Side> paretic_side;  // nullopt: "none"
  int lovett = 0;              // Lovett grade of the paretic leg, 1..5 (I..V); 0 when paretic_side is none
};

// Strict: unknown, duplicate and missing keys are refused (lovett may be absent
// or null only when paretic_side is "none"), and only JSON numbers count as
// numbers. Throws bws::Error naming the file, the key and the value, e.g.
// "s.json: height_m (2.5) must lie within [1.2, 2.2]".
SubjectFile parse_subject_file(const std::string& text, const std::string& file);
SubjectFile load_subject_file(const std::string& path);

// The body ranges a subject file allows (height 1.2 .. 2.2 m, leg length
// 0.4 .. 1.3 m and below the height, mass 30 .. 200 kg), for a body that comes
// from elsewhere (a session manifest). Throws bws::Error "<where>: height_m
// (2.5) must lie within [1.2, 2.2]", as the subject file's own check does.
void check_body(double height_m, double leg_length_m, double mass_kg, const std::string& where);

// "I".."V" for 1..5.
const char* lovett_roman(int grade);

}  // namespace bws
