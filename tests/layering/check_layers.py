#!/usr/bin/env python3
"""Fails when an include runs upward in flexlink's layer order (README, "Architecture").

Usage: check_layers.py ROOT [--plant FILE:LINE:HEADER]
Scans ROOT/include/flexlink/<layer>/ and ROOT/src/<layer>/ (and ROOT/apps and the Python module's sources
ROOT/python/src as the top layer) for
#include "flexlink/<layer>/..." lines and reports every one whose target layer is above the including file's.
--plant adds a fictitious include (to show the check fails on one); the exit code is 1 on any violation.
"""
import pathlib
import re
import sys

ORDER = ["model", "modes", "dynamics", "control", "sim", "traj", "io", "ident", "truth", "apps"]
RANK = {name: i for i, name in enumerate(ORDER)}
# the Python module sits beside the apps, but links the installed library only: not the truth plant
RANK["python"] = RANK["apps"]
NOT_FROM = {"python": {"truth"}}
# public headers "flexlink/<layer>/…" and the library's private ones "<layer>/detail/…" (src/ on the path)
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](?:flexlink/)?([a-z_]+)/')


def layer_of(path: pathlib.Path, root: pathlib.Path):
    rel = path.relative_to(root).parts
    if rel[0] in ("apps", "python"):
        return rel[0]
    if rel[0] == "include" and len(rel) > 3:
        return rel[2]
    if rel[0] == "src" and len(rel) > 2:
        return rel[1]
    return None  # top-level headers (error.hpp, version.hpp, flexlink.hpp) and src/*.cpp are not layered


def main(argv):
    root = pathlib.Path(argv[1]).resolve()
    planted = []
    if len(argv) > 3 and argv[2] == "--plant":
        f, line, header = argv[3].split(":", 2)
        planted.append((root / f, int(line), f'#include "{header}"'))
    files = [p for d in ("include/flexlink", "src", "apps", "python/src") for p in (root / d).rglob("*")
             if p.suffix in (".hpp", ".cpp", ".h")]
    violations = []
    for path in sorted(files):
        here = layer_of(path, root)
        if here is None or here not in RANK:
            continue
        lines = [(i + 1, l) for i, l in enumerate(path.read_text(encoding="utf-8").splitlines())]
        lines += [(n, text) for (p, n, text) in planted if p == path]
        for number, text in lines:
            m = INCLUDE.match(text)
            if m and m.group(1) in RANK and RANK[m.group(1)] > RANK[here]:
                violations.append(f"{path.relative_to(root)}:{number}: {here} includes {m.group(1)} "
                                  f"(above it in {' < '.join(ORDER)}): {text.strip()}")
            elif m and m.group(1) in NOT_FROM.get(here, ()):
                violations.append(f"{path.relative_to(root)}:{number}: {here} includes {m.group(1)} "
                                  f"(not part of the installed library it links): {text.strip()}")
    for v in violations:
        print(v)
    print(f"layering: {len(files)} files, {len(violations)} upward includes")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
