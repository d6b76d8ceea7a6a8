#!/usr/bin/env python3
"""Checks that the include graph of include/rlc/ points one way.

Usage: scripts/check_structure.py [REPO_ROOT]

Every folder ("room") under include/rlc/ has a place in ROOMS below. A header
in room X may include headers of X itself and of rooms listed BEFORE X, never
of a room listed after it (a room that depends on X, or may one day). A
folder missing from ROOMS is an error too, so a new room has to be placed.
Sub-rooms (transport/s7) are rooms of their own. The umbrella
include/rlc/rlc.hpp sits outside every room. Exit status 1 on any violation.
ARCHITECTURE.md explains the order.
"""
import os
import re
import sys

# Dependency order, lowest first (see ARCHITECTURE.md).
ROOMS = [
    "core",          # validation, math helpers, CRC-32
    "transport",     # transport-neutral blocks, PlcTransport, statuses (no plant)
    "transport/s7",  # S7 byte layout, codec, protocol, client (no plant)
    "basis",         # periodic hat basis
    "trajectory",    # gait trajectories, phase clock, speed ramp
    "model",         # leg dynamics, disturbance, measurement noise
    "learning",      # learning laws, learned profiles
    "control",       # controllers
    "reference",     # the soft start / soft stop blend onto the gait
    "cable",         # rope geometry, tension solvers
    "sim",           # integrator, leg plant, direct closed loop
    "virtual_plc",   # PLC program twin, virtual S7-1200, stand-in PLCs (sim, transport/s7)
    "loop",          # control loop, supervisor hook
    "runtime",       # fixed-rate runner (threads)
    "safety",        # supervisors
    "session",       # therapy session (composition root), when it exists
    "scenario",      # scenario description and TOML files
    "mujoco",        # MuJoCo plant
]
RANK = {room: i for i, room in enumerate(ROOMS)}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]rlc/([^">]+)[">]', re.M)


def room_of(path_in_rlc):
    """Room of 'transport/s7/x.hpp' → 'transport/s7'; of 'loop/x.hpp' → 'loop'."""
    parts = path_in_rlc.split("/")[:-1]
    for n in range(len(parts), 0, -1):
        candidate = "/".join(parts[:n])
        if candidate in RANK:
            return candidate
    return "/".join(parts) if parts else None


def main():
    root = os.path.join(sys.argv[1] if len(sys.argv) > 1 else ".", "include", "rlc")
    if not os.path.isdir(root):
        print(f"check_structure: no {root}", file=sys.stderr)
        return 2
    errors = []
    headers = 0
    for dirpath, _, files in os.walk(root):
        for name in sorted(files):
            full = os.path.join(dirpath, name)
            rel = os.path.relpath(full, root).replace(os.sep, "/")
            here = room_of(rel)
            if here is None:
                continue  # the umbrella rlc.hpp
            headers += 1
            if here not in RANK:
                errors.append(f"{rel}: folder '{here}' has no place in the room order")
                continue
            text = open(full, errors="replace").read()
            for m in INCLUDE.finditer(text):
                there = room_of(m.group(1))
                if there is None or there == here:
                    continue
                if there not in RANK:
                    errors.append(f"{rel}: includes rlc/{m.group(1)} from unplaced folder")
                elif RANK[there] > RANK[here]:
                    errors.append(f"{rel}: '{here}' includes rlc/{m.group(1)} "
                                  f"('{there}' comes after '{here}' in the room order)")
    for e in errors:
        print(f"check_structure: {e}")
    print(f"check_structure: {headers} headers, {len(errors)} violations")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
