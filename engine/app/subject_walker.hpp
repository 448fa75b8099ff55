#pragma once
// The virtual walker that stands in for a subject file's person: the body
// (height, leg ratio, mass) and the paretic side and Lovett level. Shared by
// `bws run --sim` (the walker is the subject) and `bws sim-rig` (the walker in
// the simulated rig a `bws run --hw` session talks to).

#include "core/subject_file.hpp"
#include "subject/walker.hpp"

namespace bws::app {

enum class WalkerUse {
  Simulated,    // the walker walks for the subject: Lovett III or IV only (what it models)
  SessionOnly,  // a live session: only the body, stand_s, rate and paretic side are used; any Lovett level
};
// Throws bws::Error naming the file, for Simulated, when the Lovett level is
// not III or IV or the body is outside the walker's body model (leg length /
// height 0.44..0.60; the subject file itself allows more).
subject::WalkerConfig walker_for(const SubjectFile& s, WalkerUse use = WalkerUse::Simulated);

}  // namespace bws::app
