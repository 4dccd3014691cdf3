#!/usr/bin/env python3
"""Checks the include rules of docs/architecture.md on every source file: each component includes only
the components below it. Usage: python3 tests/layout_check.py REPO_ROOT"""
import os
import re
import sys

# Component order, lowest first; a component may include itself and anything lower.
ORDER = ["kernels", "util", "core", "export", "ros", "model", "generators", "io", "streams", "sim", "capi", "python"]
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)


def component_of(path):
    """(component, public) of a repository path, or None for files outside the rules."""
    parts = path.split("/")
    if parts[0] == "kernels":
        return "kernels", False
    if parts[0] == "src" and len(parts) > 2:
        return parts[1], False
    if parts in (["include", "contactfuse", "contactfuse.h"], ["include", "contactfuse", "pipeline.h"]):
        return "capi", True  # the C API's headers
    if parts[:2] == ["include", "contactfuse"]:
        return (parts[2] if len(parts) > 3 else "umbrella"), True
    return None


def resolve(root, including, name):
    """The repository path a quoted include finds: the including file's folder, then the include roots."""
    for base in [os.path.dirname(including), "kernels", "src", "include"]:
        candidate = os.path.normpath(os.path.join(base, name))
        if os.path.isfile(os.path.join(root, candidate)):
            return candidate
    return None


def allowed(src, dst):
    (sc, spub), (dc, dpub) = src, dst
    if sc == "umbrella":
        return dpub
    if sc == "kernels":
        return dc == "kernels"  # the kernels depend on nothing of the project: no public header either
    if sc == "cli":  # the command line: the public API, and the leaf helpers of util
        return dpub or dc in ("util", "cli")
    if spub and not dpub:
        return False  # a public header never includes a private one
    if dc not in ORDER or sc not in ORDER:
        return False
    return ORDER.index(dc) <= ORDER.index(sc)


def main():
    root = sys.argv[1]
    problems, checked = [], 0
    for top in ["kernels", "src", "include"]:
        for folder, _, files in os.walk(os.path.join(root, top)):
            for f in files:
                if not f.endswith((".hpp", ".cpp")):
                    continue
                path = os.path.relpath(os.path.join(folder, f), root)
                src = component_of(path)
                if src is None:
                    problems.append(f"{path}: not in a component folder")
                    continue
                if src[0] not in ORDER + ["cli", "umbrella"]:
                    problems.append(f"{path}: unknown component '{src[0]}'")
                    continue
                text = open(os.path.join(root, path), encoding="utf-8").read()
                for name in INCLUDE.findall(text):
                    checked += 1
                    target = resolve(root, path, name)
                    if target is None:
                        problems.append(f'{path}: #include "{name}" is not a file of this repository')
                        continue
                    dst = component_of(target)
                    if dst is None or not allowed(src, dst):
                        problems.append(f'{path}: {src[0]} may not include "{name}" ({target})')
    # The umbrella headers include every public C++ header: contactfuse.hpp the library's, and
    # simulation.hpp the experiment's (sim/), which the library's does not.
    umbrellas = {u: open(os.path.join(root, "include/contactfuse", u), encoding="utf-8").read()
                 for u in ("contactfuse.hpp", "simulation.hpp")}
    for folder, _, files in os.walk(os.path.join(root, "include/contactfuse")):
        for f in files:
            rel = os.path.relpath(os.path.join(folder, f), os.path.join(root, "include"))
            if not f.endswith(".hpp") or rel.count("/") != 2:
                continue
            home = "simulation.hpp" if rel.startswith("contactfuse/sim/") else "contactfuse.hpp"
            other = "contactfuse.hpp" if home == "simulation.hpp" else "simulation.hpp"
            if f'#include "{rel}"' not in umbrellas[home]:
                problems.append(f"include/contactfuse/{home}: does not include {rel}")
            if f'#include "{rel}"' in umbrellas[other]:
                problems.append(f"include/contactfuse/{other}: includes {rel}, which is {home}'s")
    # Every shell script stops at the first failing command, in a pipeline too: a test whose first
    # command fails must not pass on what the last one printed.
    for top in ["scripts", "tests", ".ci"]:
        for folder, _, files in os.walk(os.path.join(root, top)):
            for f in files:
                path = os.path.join(folder, f)
                if f.endswith(".sh") or (top == ".ci" and os.path.isfile(path)):
                    checked += 1
                    if not re.search(r"^\s*set -[a-z]*o pipefail|^\s*set -o pipefail", open(path, encoding="utf-8").read(), re.M):
                        problems.append(f"{os.path.relpath(path, root)}: no `set -o pipefail`")
    for p in problems:
        print(p)
    print(f"{checked} includes and scripts checked, {len(problems)} against the rules")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
