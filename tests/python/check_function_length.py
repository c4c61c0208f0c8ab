"""Fails when a function in the project's own C++ sources is over 80 lines (issue 28: long
functions are split). A brace count over each top-level definition, after strings, character
literals and comments are removed, and with namespace braces skipped: good enough for this code,
whose style puts a definition's head at the start of a line; member functions defined inside a
class body (headers too) are found by their head one indent in.
Usage: check_function_length.py SOURCE_DIR [LIMIT]"""
import glob
import os
import re
import sys

FOLDERS = ["lib/latentslam/*/*.cc", "train/latentslam/*/*.cc", "infer/latentslam/*/*.cc",
           "ros/latentslam/*/*.cc", "apps/*.cc", "python/*.cc", "lib/latentslam/*/*.h",
           "train/latentslam/*/*.h", "infer/latentslam/*/*.h", "ros/latentslam/*/*.h", "apps/*.h"]


def long_functions(path, limit):
    depth, start, name = 0, None, None
    for i, line in enumerate(open(path).read().split("\n")):
        if re.match(r"^namespace .*\{\s*$", line) or re.match(r"^\}\s*//\s*namespace", line):
            continue
        code = re.sub(r"'(\\.|[^'\\])'", "", re.sub(r'"(\\.|[^"\\])*"', "", line.split("//")[0]))
        if depth == 0 and start is None and re.match(r"^[A-Za-z~].*\(", line) and \
                not re.match(r"^(using|struct|class|enum|static_assert|template|typedef)\b", line):
            name, head = line.strip(), i
        if depth == 0 and start is None and name and "{" in code:
            start = head
        depth += code.count("{") - code.count("}")
        if depth == 0 and start is not None:
            if i - start + 1 > limit:
                yield i - start + 1, start + 1, name
            start, name = None, None


def strip(line):
    return re.sub(r"'(\\.|[^'\\])'", "", re.sub(r'"(\\.|[^"\\])*"', "", line.split("//")[0]))


def long_methods(path, limit):
    """Member functions defined in a class body: a head indented by two spaces that opens a brace."""
    lines = open(path).read().split("\n")
    for i, line in enumerate(lines):
        if not re.match(r"^  [A-Za-z~].*\(.*\)[^;]*\{\s*$", line) or \
                re.match(r"^  (if|for|while|switch|return|else|do|case)\b", line):
            continue
        depth = 0
        for j in range(i, len(lines)):
            code = strip(lines[j])
            depth += code.count("{") - code.count("}")
            if depth == 0:
                break
        if j - i + 1 > limit:
            yield j - i + 1, i + 1, line.strip()


def main(root, limit=80):
    bad = 0
    for pattern in FOLDERS:
        for path in sorted(glob.glob(os.path.join(root, pattern))):
            found = [] if path.endswith(".h") else list(long_functions(path, limit))
            for n, line, name in found + list(long_methods(path, limit)):
                print(f"{os.path.relpath(path, root)}:{line}: {n} lines (over {limit}): {name[:80]}")
                bad += 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 80))
