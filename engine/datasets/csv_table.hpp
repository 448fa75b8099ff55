#pragma once
// A small comma-separated table reader for the recorded-data conversions
// (kinematics output CSV, reference CSV, session CSVs, the Vicon file):
// header row, named columns, numbers parsed with errors that name file, line
// and column. (engine/kinematics has its own reader for IMU formats, kept
// private to that library.)

#include <string>
#include <vector>

namespace bws::datasets {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<long> line;  // 1-based file line of each row
  long header_line = 0;

  // Index of a column; throws "path:line: missing column 'name' (have: ...)".
  size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  // The cell as a number; an empty cell is NaN when allow_empty, else an
  // error. Throws "path:line: column 'name': 'cell' is not a number", and
  // "... is not a finite number" for an infinity.
  double number(size_t row, size_t col, bool allow_empty = false) const;
  // A whole numeric column.
  std::vector<double> numbers(const std::string& name, bool allow_empty = false) const;
  // A column of joint angles in degrees, empty cells NaN (unusable samples).
  // Throws "path:line: column 'name': X is not a joint angle in degrees
  // (outside -180..180)" for a value no Euler angle can take.
  std::vector<double> joint_angles_deg(const std::string& name) const;
};

// Lines starting with comment_prefix (and blank lines) are skipped; the first
// other line is the header. Throws for a missing or header-only file and for
// a row with a different number of cells than the header.
CsvTable read_csv(const std::string& path, const std::string& comment_prefix = "#");

// Throws "path:line: column 'name' is not increasing (a then b)" unless strictly increasing.
void require_increasing(const CsvTable& t, const std::string& name, const std::vector<double>& v);

}  // namespace bws::datasets
