#!/usr/bin/env python3
"""Checks the layering of docs/ARCHITECTURE.md on every #include "..." of common/ and services/:
the math (common/model, geometry, control) includes no DDS, record, config or service header;
nothing in common/ includes services/; a service includes only common/, services/common/ and its
own directory. Prints each include that breaks a rule, with the rule, and exits 1; exits 0 when
there is none. Usage: check_layering.py [SOURCE_DIR]"""
import os
import re
import sys

MATH = ["common/model/", "common/geometry/", "common/control/"]
# The directory of the including file -> the include paths it may name ("..." paths; <...> are not checked).
ALLOWED = {
    "common/model/": ["common/model/"],
    "common/geometry/": ["common/geometry/", "common/model/"],
    "common/control/": MATH,
    "common/cli/": ["common/cli/"],
    "common/config/": MATH + ["common/config/", "idl/scenario.pb.h"],
    "common/dds/": ["common/dds/", "cyclonedds_gen/", "fastdds_msgs/"],
    "common/record/": MATH + ["common/config/", "common/dds/", "common/record/", "idl/"],
    "services/common/": ["common/", "services/common/"],
    "services/fgctl/": ["common/", "services/common/", "services/fgctl/", "idl/"],
}
SERVICES = ["governor", "nmpc", "perception", "plant_sim"]
for service in SERVICES:
    ALLOWED[f"services/{service}/"] = ["common/", "services/common/", f"services/{service}/"]

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def rule_of(path):
    for directory in sorted(ALLOWED, key=len, reverse=True):
        if path.startswith(directory):
            return directory, ALLOWED[directory]
    return None, None


def main():
    source = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    broken, checked = [], 0
    for top in ("common", "services"):
        for root, _, files in os.walk(os.path.join(source, top)):
            for name in sorted(files):
                if not name.endswith((".cc", ".h")):
                    continue
                path = os.path.relpath(os.path.join(root, name), source)
                directory, allowed = rule_of(path)
                if directory is None:
                    broken.append(f"{path}: in no layer of the table (scripts/check_layering.py ALLOWED)")
                    continue
                checked += 1
                with open(os.path.join(source, path), encoding="utf-8") as f:
                    for line_number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if m and not any(m.group(1).startswith(a) for a in allowed):
                            broken.append(f"{path}:{line_number}: includes \"{m.group(1)}\"; {directory} may include "
                                          f"only {', '.join(allowed)}")
    for b in broken:
        print(f"check_layering: {b}", file=sys.stderr)
    if broken:
        print(f"check_layering: {len(broken)} includes break the layering", file=sys.stderr)
        return 1
    print(f"check_layering: {checked} files, every include within its layer", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
