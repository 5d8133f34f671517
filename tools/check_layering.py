#!/usr/bin/env python3
"""Fails when an #include breaks the layering of common/ (common/CMakeLists.txt).

Each folder of common/ may include only the folders listed for it below (and itself);
common/ includes nothing of learner/, actor/ or tools/. Run by the build (target
check_layering) and by ctest (layering_test); prints every offending line.

  tools/check_layering.py [SOURCE_DIR]
"""
import os
import re
import sys

# What each folder of common/ may include, besides itself and proto/ where noted.
ALLOWED = {
    "util": set(),
    "env": {"util"},
    "agent": {"util", "env"},
    "ddpg": {"util", "env"},
    "run": {"util", "env", "agent", "ddpg", "proto"},
    "transport": {"util"},
    "wire": {"util", "env", "agent", "run", "transport", "proto"},
    "cli": {"util", "env", "agent", "ddpg", "run", "transport", "proto"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def layer_of(include):
    """'common/env/map.h' -> 'env'; 'proto/mndq.pb.h' -> 'proto'; others -> top folder."""
    parts = include.split("/")
    if parts[0] == "common" and len(parts) > 2:
        return parts[1]
    return parts[0] if len(parts) > 1 else None


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    common = os.path.join(root, "common")
    errors = []
    folders = sorted(d for d in os.listdir(common) if os.path.isdir(os.path.join(common, d)))
    for folder in folders:
        if folder not in ALLOWED:
            errors.append(f"common/{folder}/: a folder tools/check_layering.py does not know")
            continue
        allowed = ALLOWED[folder] | {folder}
        for name in sorted(os.listdir(os.path.join(common, folder))):
            if not name.endswith((".h", ".cc")):
                continue
            path = os.path.join(common, folder, name)
            with open(path, encoding="utf-8") as f:
                for number, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    layer = layer_of(m.group(1))
                    if layer is None or layer in allowed:
                        continue
                    if layer in ALLOWED or layer in ("learner", "actor", "tools", "proto"):
                        errors.append(f"common/{folder}/{name}:{number}: includes "
                                      f"{m.group(1)}, but common/{folder} may use only "
                                      f"{', '.join(sorted(allowed))}")
    for e in errors:
        print(e, file=sys.stderr)
    if errors:
        print(f"check_layering: {len(errors)} include(s) break the layering "
              "(common/CMakeLists.txt)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
