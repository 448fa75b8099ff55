"""tools/lcm_csv_gen.py: bad .lcm input stops the build with the file and line."""
import os
import subprocess
import sys
import tempfile
import unittest

SRC = os.environ.get("BWS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
GEN = os.path.join(SRC, "tools", "lcm_csv_gen.py")

GOOD = """package bws;
// @channel BWS_X
struct x_t
{
  int64_t utime;  // [us]
  double v_m[2];
}
"""


class GeneratorErrors(unittest.TestCase):
    def run_gen(self, name, text):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, name)
            with open(path, "w") as f:
                f.write(text)
            r = subprocess.run([sys.executable, GEN, "--out", os.path.join(d, "out"), path],
                               capture_output=True, text=True)
            outputs = sorted(os.listdir(os.path.join(d, "out"))) if r.returncode == 0 else []
            csv_cpp = ""
            if r.returncode == 0:
                with open(os.path.join(d, "out", "csv.cpp")) as f:
                    csv_cpp = f.read()
            return r.returncode, r.stderr.replace(d + os.sep, ""), outputs, csv_cpp

    def test_good_file(self):
        rc, err, outputs, csv_cpp = self.run_gen("x_t.lcm", GOOD)
        self.assertEqual(rc, 0, err)
        self.assertEqual(outputs, ["channels.hpp", "csv.cpp", "csv.hpp", "pattern.hpp", "texts.hpp"])
        self.assertIn('out += "utime_us,v_m_0,v_m_1\\n";', csv_cpp)

    def test_missing_channel(self):
        rc, err, _, _ = self.run_gen("x_t.lcm", GOOD.replace("// @channel BWS_X\n", ""))
        self.assertEqual(rc, 1)
        self.assertIn("x_t.lcm:1: missing '// @channel NAME' annotation", err)

    def test_first_field_must_be_utime(self):
        rc, err, _, _ = self.run_gen("x_t.lcm", GOOD.replace("int64_t utime;", "int64_t t;"))
        self.assertEqual(rc, 1)
        self.assertIn("x_t.lcm: the first field must be 'int64_t utime'", err)

    def test_variable_length_array(self):
        text = GOOD.replace("double v_m[2];", "int32_t n;\n  double v_m[n];")
        rc, err, _, _ = self.run_gen("x_t.lcm", text)
        self.assertEqual(rc, 1)
        self.assertIn("x_t.lcm:7: field 'v_m': array size 'n' must be a positive literal", err)

    def test_nested_type(self):
        rc, err, _, _ = self.run_gen("x_t.lcm", GOOD.replace("double v_m[2];", "bws.other_t o;"))
        self.assertEqual(rc, 1)
        self.assertIn("x_t.lcm:6: field 'o': type 'bws.other_t' is not a primitive", err)

    def test_file_name_must_match_struct(self):
        rc, err, _, _ = self.run_gen("y_t.lcm", GOOD)
        self.assertEqual(rc, 1)
        self.assertIn("y_t.lcm: file name must match the struct name 'x_t'", err)


if __name__ == "__main__":
    unittest.main()
