#pragma once
// C3D, the binary motion-capture format gait labs and public gait datasets
// (e.g. Plug-in Gait outputs: LHipAngles, LKneeAngles as 3D "points" in
// degrees) are distributed in (https://www.c3d.org). No C3D library is
// packaged for Debian, so this is a reader of the part the project uses: the
// parameter section (groups and parameters by name) and the 3D point data.
// Analog data is skipped over, not read.
//
// Intel (processor type 84) and MIPS (86, big-endian) files, integer (scaled
// by POINT:SCALE) or floating-point point data. DEC (85) files are refused
// with a message (their float format is not supported). A point sample
// whose residual word is negative (the C3D mark of "not seen") is NaN.
//
// Bad files are refused naming the file and the byte offset or parameter
// (not a C3D file, a parameter section or record running past the end of the
// file, POINT:USED larger than the labels, a data start before the
// parameters). A file cut off inside its data keeps the whole frames before
// the cut, with a warning, like the text readers' cut-off last row.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace bws::datasets {

struct C3dFile {
  std::string path;
  double rate_hz = 0;                      // POINT:RATE (or the header's)
  long first_frame = 1;                    // the header's first frame number (1-based)
  size_t frames = 0;                       // frames read
  std::vector<std::string> labels;         // POINT:LABELS (+ LABELS2 ...), trimmed, as written
  std::string units;                       // POINT:UNITS, e.g. "mm"
  std::vector<float> xyz;                  // frames x labels x 3, NaN for a point not seen
  std::vector<std::string> warnings;       // e.g. a cut-off data section

  // Index of the point named `name`, exactly or after a "Subject:" prefix
  // (Vicon Nexus writes "Subject:LHipAngles"); -1 if there is none. Throws
  // if two labels match (two subjects in one file).
  int find(std::string_view name) const;
  float at(size_t frame, size_t point, int axis) const { return xyz[(frame * labels.size() + point) * 3 + axis]; }
};

C3dFile read_c3d(const std::string& path);

// True for a path whose name ends in .c3d (any case): how read_flexion()
// tells a C3D file from a text table.
bool has_c3d_extension(const std::string& path);

}  // namespace bws::datasets
