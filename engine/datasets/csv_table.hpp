#pragma once
// A small table reader for the recorded-data conversions (kinematics output
// CSV, reference CSV, session CSVs, the Vicon file, OpenSim .mot/.sto joint
// angles): header row, named columns, numbers parsed with errors that name
// file, line and column. (engine/kinematics has its own reader for IMU
// formats, kept private to that library.)

#include <map>
#include <string>
#include <vector>

namespace bws::datasets {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<long> line;  // 1-based file line of each row
  long header_line = 0;
  // A last line without its newline and with fewer cells than the header
  // (the file was cut off inside a row, e.g. by a crash while writing) is
  // left out, and said here: "path:line: the file ends inside this row ...".
  std::vector<std::string> warnings;

  // Index of a column; throws "path:line: missing column 'name' (have: ...)".
  size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  // The cell as a number; an empty cell is NaN when allow_empty, else an
  // error. Throws "path:line: column 'name': 'cell' is not a number", and
  // "... is not a finite number" for an infinity.
  double number(size_t row, size_t col, bool allow_empty = false) const;
  // A whole numeric column.
  std::vector<double> numbers(const std::string& name, bool allow_empty = false) const;
  // A column of joint angles in degrees (each cell times to_degrees: 1 for a
  // column in degrees, 180/pi for one in radians), empty cells NaN (unusable
  // samples). Throws "path:line: column 'name': X is not a joint angle in
  // degrees (outside -180..180)" for a value no Euler angle can take.
  std::vector<double> joint_angles_deg(const std::string& name, double to_degrees = 1.0) const;
  // How often a column name appears (an OpenSim table may repeat one, e.g.
  // its two force plates' ground_force_vx; a repeated column that is read is
  // refused by whoever reads it).
  size_t count(const std::string& name) const;
};

// The first 12 of `names`, comma-separated ("..." after them), for messages.
std::string names_summary(const std::vector<std::string>& names);

// Lines starting with comment_prefix (and blank lines) are skipped; the first
// other line is the header. Cells are separated by commas; by semicolons
// when the header has no comma (a spreadsheet's CSV where the comma is the
// decimal mark: its numbers' decimal commas are read as points); by tabs
// when it has neither. Throws for a missing or header-only file and for a
// row with a different number of cells than the header.
CsvTable read_csv(const std::string& path, const std::string& comment_prefix = "#");

// An OpenSim storage or motion file (.sto / .mot, OpenSim 4 and the older
// SIMM layout): a header block of "key=value" or "key value" lines ended by
// an "endheader" line, then a line of column names and the rows, separated by
// tabs (or by runs of blanks when the names line has no tab). The header's
// keys (inDegrees, DataType, nRows, ...) are in `keys`.
struct OpenSimTable {
  CsvTable table;
  std::map<std::string, std::string> keys;
};
// True when one of the file's first 200 lines is "endheader".
bool is_opensim_table(const std::string& path);
// Throws naming file and line: no endheader, no column names after it, a row
// with another number of cells than the names line, no rows.
OpenSimTable read_opensim_table(const std::string& path);

// Throws "path:line: column 'name' is not increasing (a then b)" unless strictly increasing.
void require_increasing(const CsvTable& t, const std::string& name, const std::vector<double>& v);

}  // namespace bws::datasets
