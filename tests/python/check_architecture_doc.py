"""Fails when a public header under lib/, train/, infer/ or ros/ is not listed in
docs/architecture.md ("Every header, by layer"), or the list names a header that is gone.
Usage: check_architecture_doc.py SOURCE_DIR"""
import glob
import os
import re
import sys


def main(root):
    doc = open(os.path.join(root, "docs/architecture.md")).read()
    listed = set()
    folder = None
    for line in doc.split("## Every header, by layer", 1)[1].split("\n## ", 1)[0].splitlines():
        m = re.fullmatch(r"`((?:lib|train|infer|ros)/latentslam/\w+/)`", line.strip())
        if m:
            folder = m.group(1)
        m = re.match(r"- `(\w+\.h)`: \S", line)
        if m and folder:
            listed.add(folder + m.group(1))
    present = {os.path.relpath(h, root) for r in ("lib", "train", "infer", "ros")
               for h in glob.glob(os.path.join(root, r, "latentslam/*/*.h"))}
    missing, gone = sorted(present - listed), sorted(listed - present)
    for h in missing:
        print(f"docs/architecture.md: {h} is not in \"Every header, by layer\"")
    for h in gone:
        print(f"docs/architecture.md: lists {h}, which does not exist")
    print(f"{len(present)} headers, {len(listed)} listed")
    return 1 if missing or gone else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
