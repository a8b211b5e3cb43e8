#!/usr/bin/env python3
"""The workspace's rust-version must be at least every dependency's rust-version
(from `cargo metadata`): run in .ci/run, it fails when a dependency update raises the
real minimum above the one the manifest states."""
import json
import subprocess
import sys


def parse(v):
    parts = [int(x) for x in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


meta = json.loads(
    subprocess.check_output(
        ["cargo", "metadata", "--format-version", "1", "--all-features", "--locked", "--filter-platform", "x86_64-unknown-linux-gnu"]
    )
)
members = set(meta["workspace_members"])
ours = {p["name"]: p.get("rust_version") for p in meta["packages"] if p["id"] in members}
resolved = {n["id"] for n in meta["resolve"]["nodes"]}
need = max(
    (
        (parse(p["rust_version"]), p["name"])
        for p in meta["packages"]
        if p["id"] in resolved and p["id"] not in members and p.get("rust_version")
    ),
    default=((0,), "-"),
)
bad = [n for n, v in ours.items() if v is None or parse(v) < need[0]]
print(f"rust-version: ours {ours}, highest dependency {'.'.join(map(str, need[0]))} ({need[1]})")
if bad:
    print(f"error: rust-version of {bad} is below what {need[1]} needs", file=sys.stderr)
    sys.exit(1)
