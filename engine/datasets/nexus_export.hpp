#pragma once
// Vicon Nexus's text export of a trial (File > Export > CSV, or the pipeline
// operation "Export ASCII"): besides C3D (c3d.hpp) the form a gait lab's
// Plug-in Gait joint angles and centre of mass most often leave Nexus in.
// The file is one or more sections, each
//
//   Model Outputs                        its name (Devices, Joints, Model Outputs, Segments, Trajectories, ...)
//   100                                  its rate in Hz
//   ,,Subject:LHipAngles,,,Subject:...   each output's name over its first column
//   Frame,Sub Frame,X,Y,Z,X,Y,Z,...      the components, one per column
//   ,,deg,deg,deg,mm,mm,mm,...           their units (older exports have no such line)
//   1,0,12.5,-3.1,4.0,...                one row per frame; an empty cell is a frame
//                                        where the output was not computed (a gap)
//
// and a blank line before the next section. Comma-separated (.csv) or
// tab-separated (.txt); a byte-order mark, Windows line ends and lines
// padded with separators are allowed. Only the layout is read here; what a
// section means is the caller's (flexion_table.cpp: RHipAngles X, recorded.cpp:
// CentreOfMass Z).
//
// Errors name the file and line: a section without its rate, its Frame line
// or rows, a row wider than its Frame line, a cell that is not a number (when
// read, by CsvTable), names that do not line up with their columns (an
// output with a component twice, checked for a section when it is read). A file cut off inside its last row keeps the rows
// before it, with a warning (the rule of core/input_file.hpp); a row that is
// merely short (its last outputs not computed) reads as gaps.

#include "datasets/csv_table.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace bws::datasets {

// One named output of a section and its columns in the section's table.
struct NexusOutput {
  static constexpr size_t kNotRead = static_cast<size_t>(-1);
  std::string label;                           // as written, e.g. "Subject:RHipAngles"
  size_t first_column = 0;                     // into NexusSection::table; kNotRead: left out by the selection
  std::vector<std::string> components, units;  // one per column: X Y Z, deg deg deg ("" without a units line)
};

struct NexusSection {
  std::string name;  // e.g. "Model Outputs"
  double rate_hz = 0;
  long line = 0;  // file line of its name
  // Columns "Frame", "Sub Frame", then "<label> <component>" for each output's
  // columns (e.g. "Subject:RHipAngles X"); rows and their file lines.
  CsvTable table;
  std::vector<NexusOutput> outputs;
  bool rows_read = true;  // false: a section the selection left out (its rows were skipped)

  // Index into `outputs` of the one named `name` (exactly or after a
  // "Subject:" prefix), -1 if none; throws for two subjects' outputs.
  int find(std::string_view name) const;
  // The table's column name for component `component` of output `index`;
  // throws naming the file and the section's Frame line when the output has
  // no such component.
  std::string column(size_t index, const std::string& component) const;
  // Its unit ("" when the export has no units line).
  std::string unit(size_t index, const std::string& component) const;
  // Each row's time, (Frame - 1) / rate_hz: frame 1 at 0 s, as for a C3D
  // file's first frame (flexion_table.hpp); throws naming the line where
  // the frame numbers do not increase.
  std::vector<double> times_s() const;
};

struct NexusExport {
  std::string path;
  std::vector<NexusSection> sections;
  std::vector<std::string> warnings;  // e.g. the file cut off inside its last row

  // The section named `name`; throws "path: no 'NAME' section (it has:
  // Devices, Trajectories); <hint>" when there is none.
  const NexusSection& section(const std::string& name, const std::string& hint) const;
};

// True when the file starts (after blank lines) as a Nexus export does: a
// name alone on its line, a rate, a line of names, a line starting
// "Frame". How read_flexion() and the reference readers tell it from a
// plain CSV table.
bool is_nexus_export(const std::string& path);

// What to keep of an export: the rows of one section, and of its columns
// Frame, Sub Frame and those of the outputs named (exactly or after a
// "Subject:" prefix). The other sections' headers are read (their names, in
// messages) and their rows skipped, checked for nothing but their end. A
// trial's export holds every section and Plug-in Gait's ~100 outputs (a
// Devices section of force plates and EMG at 1000 Hz or more: hundreds of
// MB), of which a caller reads a few columns.
struct NexusSelection {
  std::string section;
  std::vector<std::string> outputs;
};

// Reads the file as it streams by; without a selection every section, row
// and column is kept.
NexusExport read_nexus_export(const std::string& path, const NexusSelection* selection = nullptr);

}  // namespace bws::datasets
