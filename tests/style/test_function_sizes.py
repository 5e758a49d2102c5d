#!/usr/bin/env python3
"""Unit test of deploy/lint/function_sizes.py on small C++ files made here."""
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
CHECK = os.path.join(HERE, "..", "..", "deploy", "lint", "function_sizes.py")


def body(lines):
    return "".join(f"  x += {i};\n" for i in range(lines))


class FunctionSizes(unittest.TestCase):
    def run_check(self, source, limit=10):
        with tempfile.NamedTemporaryFile("w", suffix=".cpp", delete=False) as f:
            f.write(source)
        try:
            p = subprocess.run([sys.executable, CHECK, "--max", str(limit), f.name], capture_output=True, text=True)
        finally:
            os.unlink(f.name)
        return p.returncode, p.stdout

    def test_a_short_function_passes(self):
        rc, out = self.run_check("int f(int x) {\n" + body(5) + "  return x;\n}\n")
        self.assertEqual(rc, 0, out)

    def test_a_long_function_is_named_with_its_length(self):
        rc, out = self.run_check("namespace a {\nint f(int x) {\n" + body(12) + "  return x;\n}\n}  // namespace a\n")
        self.assertEqual(rc, 1)
        self.assertIn(":2: f is 15 lines (at most 10)", out)

    def test_members_constructors_and_qualifiers_count(self):
        src = ("struct S {\n  int g(int x) const {\n" + body(12) + "  return x;\n  }\n};\n"
               "S::S() : v_(0) {\n" + body(12) + "}\n")
        rc, out = self.run_check(src)
        self.assertEqual(rc, 1)
        self.assertIn("g is", out)
        self.assertIn("S::S is", out)

    def test_control_blocks_and_lambdas_belong_to_their_function(self):
        src = ("int f(int x) {\n  if (x) {\n    x = 1;\n  }\n  auto l = [&](int y) {\n    return y;\n  };\n"
               "  for (int i = 0; i < 2; ++i) {\n    x += l(i);\n  }\n  return x;\n}\n")
        rc, out = self.run_check(src, limit=12)
        self.assertEqual(rc, 0, out)
        rc, out = self.run_check(src, limit=11)
        self.assertEqual(rc, 1)
        self.assertEqual(out.count(" is "), 1, out)  # f alone, not its blocks

    def test_braces_in_strings_and_comments_do_not_count(self):
        src = 'int f() {\n  const char* s = "}}}{";\n  // }\n  /* { */\n  auto r = R"({)";\n  return 0;\n}\n'
        rc, out = self.run_check(src, limit=7)
        self.assertEqual(rc, 0, out)

    def test_a_marked_table_is_excepted(self):
        rc, out = self.run_check("// lint: table (rows)\nint f(int x) {\n" + body(20) + "  return x;\n}\n")
        self.assertEqual(rc, 0, out)


if __name__ == "__main__":
    unittest.main()
