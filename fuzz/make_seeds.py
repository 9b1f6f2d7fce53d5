#!/usr/bin/env python3
"""Writes the small PCD/PLY seed files of fuzz/seeds/ (committed; rerun only to change them).

Every seed is a valid cloud that ReadPointCloud() accepts: ascii, binary and
binary_compressed PCD, ascii and binary PLY, organised and not, with NaN
points, labels and colour, so the fuzzer starts from every reader path.
"""
import os
import struct

SEEDS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "seeds")
NAN = float("nan")


def points(count, organised_nan=False):
    pts = []
    for i in range(count):
        x, y, z = 0.01 * i, -0.02 * (i % 3), 0.5 + 0.003 * i
        if organised_nan and i % 4 == 1:
            x = y = z = NAN
        pts.append((x, y, z, 0x00A01E3C + i, 2 + i % 3))
    return pts


def pcd_header(fields, sizes, types, width, height, data, viewpoint="0 0 0 1 0 0 0"):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\n"
            f"TYPE {' '.join(types)}\nCOUNT {' '.join('1' for _ in fields)}\n"
            f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT {viewpoint}\n"
            f"POINTS {width * height}\nDATA {data}\n").encode()


def lzf_literals(data):
    """LZF stream of literal runs only (control byte = run length - 1, at most 32)."""
    out = bytearray()
    for start in range(0, len(data), 32):
        chunk = data[start:start + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def write(name, data):
    with open(os.path.join(SEEDS, name), "wb") as f:
        f.write(data)


def main():
    os.makedirs(SEEDS, exist_ok=True)

    # Unorganised ascii x y z.
    pts = points(6)
    body = "".join(f"{x:.4f} {y:.4f} {z:.4f}\n" for x, y, z, _, _ in pts)
    write("ascii_xyz.pcd", pcd_header("x y z".split(), [4] * 3, "FFF", 6, 1, "ascii") +
          body.encode())

    # Organised 3 x 2 ascii with NaN, uint32 rgb and label, viewpoint.
    pts = points(6, organised_nan=True)
    body = "".join(f"{x} {y} {z} {rgb} {label}\n" for x, y, z, rgb, label in pts)
    write("ascii_organised_rgb_label.pcd",
          pcd_header("x y z rgb label".split(), [4] * 5, "FFFUU", 3, 2, "ascii",
                     "0.1 0.2 0.3 0 1 0 0") + body.encode())

    # Binary, label first, double coordinates, float rgb.
    pts = points(5)
    body = b"".join(struct.pack("<HdddI", label, x, y, z, rgb) for x, y, z, rgb, label in pts)
    write("binary_double_label_rgb.pcd",
          pcd_header("label x y z rgb".split(), [2, 8, 8, 8, 4], "UFFFF", 5, 1, "binary") + body)

    # Organised 4 x 2 binary with NaN and rgba.
    pts = points(8, organised_nan=True)
    body = b"".join(struct.pack("<fffI", x, y, z, rgb | 0xFF000000) for x, y, z, rgb, _ in pts)
    write("binary_organised_rgba.pcd",
          pcd_header("x y z rgba".split(), [4] * 4, "FFFU", 4, 2, "binary") + body)

    # binary_compressed: fields stored one after the other, then LZF.
    pts = points(6, organised_nan=True)
    soa = b"".join(b"".join(struct.pack("<f", p[axis]) for p in pts) for axis in range(3))
    soa += b"".join(struct.pack("<I", p[4]) for p in pts)
    compressed = lzf_literals(soa)
    write("compressed_organised_label.pcd",
          pcd_header("x y z label".split(), [4] * 4, "FFFU", 3, 2, "binary_compressed") +
          struct.pack("<II", len(compressed), len(soa)) + compressed)

    # ascii PLY with colour.
    pts = points(5)
    header = ("ply\nformat ascii 1.0\ncomment seed\nelement vertex 5\nproperty float x\n"
              "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
              "property uchar blue\nend_header\n")
    body = "".join(f"{x:.4f} {y:.4f} {z:.4f} {(rgb >> 16) & 255} {(rgb >> 8) & 255} {rgb & 255}\n"
                   for x, y, z, rgb, _ in pts)
    write("ascii_rgb.ply", (header + body).encode())

    # Binary little-endian PLY with double coordinates, a label and a face.
    pts = points(4)
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\n"
              "property double y\nproperty double z\nproperty uint label\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n")
    body = b"".join(struct.pack("<dddI", x, y, z, label) for x, y, z, _, label in pts)
    body += struct.pack("<Biii", 3, 0, 1, 2)
    write("binary_le_label.ply", header.encode() + body)

    # Binary big-endian PLY, organised through obj_info, with alpha.
    pts = points(6, organised_nan=True)
    header = ("ply\nformat binary_big_endian 1.0\nobj_info num_cols 3\nobj_info num_rows 2\n"
              "element vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\n"
              "property uchar alpha\nend_header\n")
    body = b"".join(struct.pack(">fffBBBB", x, y, z, (rgb >> 16) & 255, (rgb >> 8) & 255,
                                rgb & 255, 255) for x, y, z, rgb, _ in pts)
    write("binary_be_organised_rgba.ply", header.encode() + body)

    # ascii PLY, organised 3 x 2 through obj_info and a range_grid (PCL's own
    # layout without a camera element: NaN vertices dropped, empty cells).
    header = ("ply\nformat ascii 1.0\nobj_info num_cols 3\nobj_info num_rows 2\n"
              "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
              "element range_grid 6\nproperty list uchar int vertex_indices\nend_header\n")
    body = "0 0 1\n0.1 0 1\n0.2 0 1\n0.3 0 1\n1 0\n0\n1 1\n1 2\n0\n1 3\n"
    write("ascii_range_grid.ply", (header + body).encode())

    # Binary PLY with a camera element that sets the organised size.
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
              "property float y\nproperty float z\nelement camera 1\nproperty float view_px\n"
              "property float view_py\nproperty float view_pz\nproperty int viewportx\n"
              "property int viewporty\nend_header\n")
    body = b"".join(struct.pack("<fff", 0.1 * i, 0.0, 1.0) for i in range(4))
    body += struct.pack("<fffii", 0.0, 0.0, 0.0, 2, 2)
    write("binary_camera.ply", header.encode() + body)


if __name__ == "__main__":
    main()
