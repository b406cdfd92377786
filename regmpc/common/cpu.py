"""What the CPU says about itself in Linux's /proc/cpuinfo (absent elsewhere: callers fall back)."""

from __future__ import annotations

import pathlib

CPUINFO = pathlib.Path("/proc/cpuinfo")


def cpuinfo_field(name: str, cpuinfo: pathlib.Path = CPUINFO) -> str | None:
    """The first processor's ``name`` line of /proc/cpuinfo (e.g. "model name", "flags"), or None
    where the file or the line is missing (not Linux, a sandbox, an architecture without it)."""
    try:
        lines = cpuinfo.read_text().splitlines()
    except OSError:
        return None
    for line in lines:
        key, sep, value = line.partition(":")
        if sep and key.strip() == name:
            return value.strip()
    return None
