#!/usr/bin/env python3
"""Rebuilds fuzz/corpus/cmap_loader after a change of the .cmap format (FORMAT_VERSION).

    cargo build --release && python3 fuzz/regenerate_cmap_corpus.py

Two small valid maps of cube_on_plane (40 samples, keep = 2; cells of 5 and 2 scaled N) and damaged
copies of the first: one corrupt byte, a future version, a garbage body resealed with a good
checksum, trailing bytes, a truncated body and a truncated header. tests/cmap_file.rs replays them.
"""
import os, struct, subprocess, tempfile, zlib

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
out = os.path.join(root, "fuzz", "corpus", "cmap_loader")
binary = os.path.join(root, "target", "release", "comply")
task = open(os.path.join(root, "tasks", "cube_on_plane.toml")).read()
task = task.replace("[sampling]\n", "[sampling]\nkeep = 2\n", 1)


def build(name, *flags):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "cube_on_plane.toml")
        open(path, "w").write(task)
        target = os.path.join(out, name)
        subprocess.run([binary, "build", path, "--samples", "40", "--backend", "cpu",
                        "--out", target, *flags], check=True, capture_output=True)
        return open(target, "rb").read()


def seal(body_and_header):
    return body_and_header + struct.pack("<I", zlib.crc32(body_and_header))


good = build("cube_on_plane.cmap", "--cell", "5")
build("cube_on_plane_fine_cells.cmap", "--cell", "2")
unsealed = good[:-4]
version = struct.unpack("<I", good[4:8])[0]
damaged = {
    "corrupt_byte.cmap": good[:len(good) // 3] + bytes([good[len(good) // 3] ^ 0x10]) + good[len(good) // 3 + 1:],
    "future_version.cmap": seal(good[:4] + struct.pack("<I", version + 1) + unsealed[8:]),
    "resealed_garbage_body.cmap": seal(unsealed[:16] + bytes((i * 37 + 11) & 0xFF for i in range(24)) + unsealed[40:]),
    "trailing_bytes.cmap": good + b"\0\0",
    "truncated_body.cmap": good[:len(good) // 2],
    "truncated_header.cmap": good[:10],
}
for name, data in damaged.items():
    open(os.path.join(out, name), "wb").write(data)
print(f"format version {version}: {len(damaged) + 2} files in {out}")
