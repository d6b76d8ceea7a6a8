#!/usr/bin/env python3
"""A consumer of one rlc header compiles warning-free and pulls in no sockets or threads.

Usage: scripts/check_umbrella.py CXX HEADER -- COMPILER_FLAGS...
  e.g. scripts/check_umbrella.py g++ rlc/rlc.hpp -- -Iinclude -isystem /usr/include/eigen3

Compiles `#include <HEADER>` with -std=c++20 -Wall -Wextra -Wpedantic -Werror,
then reads its preprocessed output (-E) and fails when
- <sys/socket.h> is entered at all, or
- <pthread.h> is entered from anything but the C++ standard library's own
  threading layer (libstdc++'s bits/gthr-default.h, which every program
  using <memory> or <chrono> gets; a header of ours including <pthread.h>
  or <sched.h>-style POSIX threading is what this check is for).
Because the standard library may already have entered <pthread.h> (and an
include guard then hides a second include), the rlc headers reachable from
HEADER are also read directly: none of them may include a POSIX socket or
thread header (FORBIDDEN below). Exit status 1 on failure.
"""
import os
import re
import subprocess
import sys
import tempfile

FORBIDDEN = {"pthread.h", "sched.h", "sys/mman.h", "thread", "sys/socket.h", "netdb.h",
             "poll.h", "unistd.h", "arpa/inet.h", "netinet/in.h", "netinet/tcp.h"}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]', re.M)
MARKER = re.compile(r'^# \d+ "([^"]+)"((?: \d)*)$')
STD_THREADING = re.compile(r"/bits/gthr[-a-z]*\.h$")


def reachable_rlc_problems(header, include_dirs):
    """System headers from FORBIDDEN included by rlc headers reachable from `header`."""
    seen, todo, problems = set(), [header], []
    while todo:
        h = todo.pop()
        if h in seen:
            continue
        seen.add(h)
        path = next((f"{d}/{h}" for d in include_dirs if os.path.isfile(f"{d}/{h}")), None)
        if path is None:
            continue
        for m in INCLUDE.finditer(open(path, errors="replace").read()):
            name = m.group(2)
            if name.startswith("rlc/"):
                todo.append(name)
            elif name in FORBIDDEN:
                problems.append(f"{h} includes <{name}>")
    return problems


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    cxx, header = sys.argv[1], sys.argv[2]
    flags = sys.argv[4:] if len(sys.argv) > 3 and sys.argv[3] == "--" else sys.argv[3:]
    base = [cxx, "-std=c++20", "-Wall", "-Wextra", "-Wpedantic", "-Werror", *flags, "-x", "c++"]
    source = f"#include <{header}>\nint main() {{ return 0; }}\n"
    with tempfile.TemporaryDirectory() as tmp:
        src = f"{tmp}/consumer.cpp"
        open(src, "w").write(source)
        r = subprocess.run([*base, "-fsyntax-only", src], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"check_umbrella: <{header}> does not compile warning-free:\n{r.stderr}")
            return 1
        r = subprocess.run([*base, "-E", src], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"check_umbrella: preprocessing <{header}> failed:\n{r.stderr}")
            return 1
    include_dirs = [f[2:] for f in flags if f.startswith("-I") and len(f) > 2]
    stack, problems = [], reachable_rlc_problems(header, include_dirs)
    for line in r.stdout.splitlines():
        m = MARKER.match(line)
        if not m:
            continue
        path, flags_ = m.group(1), m.group(2).split()
        if "1" in flags_:  # entering `path` from the file on top of the stack
            parent = stack[-1] if stack else "<consumer>"
            if path.endswith("/sys/socket.h"):
                problems.append(f"sys/socket.h included from {parent}")
            elif path.endswith("/pthread.h") and not STD_THREADING.search(parent):
                problems.append(f"pthread.h included from {parent}")
            stack.append(path)
        elif "2" in flags_:  # back in `path`
            while stack and stack[-1] != path:
                stack.pop()
        elif not stack:
            stack.append(path)
    for p in problems:
        print(f"check_umbrella: <{header}>: {p}")
    if problems:
        return 1
    print(f"check_umbrella: <{header}> compiles warning-free; no sys/socket.h, "
          "no pthread.h beyond the standard library's own")
    return 0


if __name__ == "__main__":
    sys.exit(main())
