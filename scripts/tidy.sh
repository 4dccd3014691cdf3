#!/usr/bin/env bash
# clang-tidy (.clang-tidy, clang-tidy 14) on C++ files of the tree, against BUILD/compile_commands.json.
#   scripts/tidy.sh [BASE]   the lines changed since BASE (default: the parent commit HEAD~1, or nothing
#                            to check without one), working tree included: each changed .cpp file, and
#                            the changed lines of the headers it includes (CI: scripts/test.sh)
#   scripts/tidy.sh --all    every .cpp file of the compilation database (kernels/, src/, tests/, ...)
# BUILD_DIR (default build) must be configured: CMakeLists.txt exports the compilation database.
# Exit status 1 when clang-tidy reports anything (.clang-tidy makes every check an error).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-tidy > /dev/null || { echo "tidy.sh: no clang-tidy (scripts/setup.sh installs it)"; exit 1; }
exec python3 - "${BUILD_DIR:-build}" "$@" <<'PY'
import atexit, concurrent.futures, json, os, re, shlex, shutil, subprocess, sys, tempfile

build, args = sys.argv[1], sys.argv[2:]
every = args[:1] == ["--all"]
base = (args[1:] if every else args)[:1] or ["HEAD~1"]
base = base[0]
database = os.path.join(build, "compile_commands.json")
if not os.path.isfile(database):
    sys.exit(f"tidy.sh: no {database} (configure {build} first)")
root = os.getcwd()
# The database is GCC's. Its precompiled headers (-include cmake_pch.hxx, beside GCC's .gch that clang
# cannot read) become plain copies of the headers they list, in a database of our own.
scratch = tempfile.mkdtemp(prefix="contactfuse-tidy-")
atexit.register(shutil.rmtree, scratch, True)
sources, entries, copies = set(), [], {}
for entry in json.load(open(database)):
    path = os.path.relpath(os.path.join(entry["directory"], entry["file"]), root)
    if not path.endswith(".cpp") or path.startswith(("..", build + os.sep)):
        continue
    sources.add(path)
    words = shlex.split(entry["command"])
    for i, word in enumerate(words):
        if word == "-include" and i + 1 < len(words) and words[i + 1].endswith("cmake_pch.hxx"):
            pch = words[i + 1]
            if pch not in copies:
                copies[pch] = os.path.join(scratch, f"pch_{len(copies)}.hxx")
                shutil.copyfile(pch, copies[pch])
            words[i + 1] = copies[pch]
    entry["command"] = shlex.join(w for w in words if w != "-Winvalid-pch")
    entries.append(entry)
with open(os.path.join(scratch, "compile_commands.json"), "w") as f:
    json.dump(entries, f)

jobs = []  # (file, line filter or None for every line)
if every:
    jobs = [(f, None) for f in sorted(sources)]
else:
    if subprocess.run(["git", "rev-parse", "--verify", "--quiet", base + "^{commit}"], capture_output=True).returncode:
        print(f"tidy.sh: no commit '{base}' to compare with: nothing to check")
        sys.exit(0)
    diff = subprocess.run(["git", "diff", "-U0", base, "--", "*.cpp", "*.hpp", "*.h"],
                          capture_output=True, text=True, check=True).stdout
    changed, current = {}, None
    for row in diff.splitlines():
        if row.startswith("+++ "):
            current = row[6:] if row.startswith("+++ b/") else None
        elif row.startswith("@@") and current:
            m = re.match(r"@@ -\d+(?:,\d+)? \+(\d+)(?:,(\d+))? @@", row)
            start, count = int(m.group(1)), int(m.group(2) or 1)
            if count:
                changed.setdefault(current, []).append([start, start + count - 1])
    headers = [{"name": f, "lines": r} for f, r in changed.items() if not f.endswith(".cpp")]
    jobs = [(f, [{"name": f, "lines": r}] + headers) for f, r in sorted(changed.items()) if f in sources]
if not jobs:
    print(f"tidy.sh: no C++ source of {database} changed since {base}")
    sys.exit(0)

# The database is GCC's: clang is told to ignore the options it does not know.
extra = ["-extra-arg=-Wno-unknown-warning-option", "-extra-arg=-Wno-unused-command-line-argument"]
def tidy(job):
    path, lines = job
    command = ["clang-tidy", "-quiet", "-p", scratch] + extra
    if lines is not None:
        command.append("-line-filter=" + json.dumps(lines, separators=(",", ":")))
    done = subprocess.run(command + [path], capture_output=True, text=True)
    return path, done.returncode, done.stdout.strip()

print(f"tidy.sh: clang-tidy on {len(jobs)} files" + (" (every line)" if every else f" (lines changed since {base})"))
failed = []
with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
    for path, code, out in pool.map(tidy, jobs):
        if code != 0 or re.search(r": (warning|error):", out):
            failed.append(path)
            print(out)
if failed:
    print(f"tidy.sh: {len(failed)} of {len(jobs)} files have findings: " + ", ".join(failed))
    sys.exit(1)
print(f"tidy.sh: {len(jobs)} files clean")
PY
