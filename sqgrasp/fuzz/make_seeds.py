#!/usr/bin/env python3
"""Writes the seed corpora of sqgrasp/fuzz/seeds/ (committed; rerun only to change them).

  sqgrasp/fuzz/make_seeds.py [--sqgrasp build/bin/sqgrasp]

cloud_reader/: small PCD/PLY files that ReadPointCloud() accepts: ascii,
binary and binary_compressed PCD, ascii and binary PLY, organised and not, with
NaN points, labels and colour, so the fuzzer starts from every reader path.

robot_yaml/: the bundled robots/*.yaml (first byte 0 or 2: fuzzed as the YAML,
its URDF the bundled UR5's or Panda's) and robots/*.urdf (first byte 1 or 3:
fuzzed as the URDF, with the bundled UR5 or Panda YAML), and small variations
of the UR5's: comments stripped, flow style, the kdl solver, a tool offset, no
collision model, and continuous, prismatic, mimic and extra fixed joints.

reach_map/: coarse UR5 and Panda maps written by `sqgrasp reach build` (the
CLI given by --sqgrasp), each behind a first byte 0 (read as it is) and 1 (the
fuzzer rewrites the checksum first), and truncations behind a 1.
"""
import argparse
import os
import re
import struct
import subprocess
import tempfile

# The project root: this file is sqgrasp/fuzz/make_seeds.py.
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SEEDS = os.path.join(ROOT, "sqgrasp", "fuzz", "seeds")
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


def write_seed(folder, name, data):
    os.makedirs(os.path.join(SEEDS, folder), exist_ok=True)
    with open(os.path.join(SEEDS, folder, name), "wb") as f:
        f.write(data)


def write_cloud_seeds():
    def write(name, data):
        write_seed("cloud_reader", name, data)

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


def robot_file(name):
    with open(os.path.join(ROOT, "robots", name)) as f:
        return f.read()


def without_comments(yaml):
    lines = (re.sub(r"\s+#.*$", "", line) for line in yaml.splitlines())
    return "".join(line + "\n" for line in lines if line.strip() and not line.startswith("#"))


def write_robot_seeds():
    # The fuzzer's first byte: bit 0 clear fuzzes the YAML, set the URDF; bit
    # 1 clear takes the other file from the bundled UR5, set from the Panda.
    def write_yaml(name, text, panda=False):
        write_seed("robot_yaml", name, bytes([2 if panda else 0]) + text.encode())

    def write_urdf(name, text, panda=False):
        write_seed("robot_yaml", name, bytes([3 if panda else 1]) + text.encode())

    for robot in ("ur5", "ur5e", "panda"):
        write_yaml(f"{robot}.yaml", robot_file(f"{robot}.yaml"))
        write_urdf(f"{robot}.urdf", robot_file(f"{robot}.urdf"))
    write_yaml("panda_with_panda.yaml", robot_file("panda.yaml"), panda=True)
    write_urdf("panda_with_panda.urdf", robot_file("panda.urdf"), panda=True)
    write_yaml("panda_kdl_with_panda.yaml",
               without_comments(robot_file("panda.yaml"))
               .replace("solver: panda", "solver: kdl").replace("q7_samples: 36", "restarts: 1"),
               panda=True)

    yaml = without_comments(robot_file("ur5.yaml"))
    write_yaml("ur5_plain.yaml", yaml)
    write_yaml("ur5_kdl.yaml", re.sub(r"  solver: ur\n  dh: .*\n",
                                      "  solver: kdl\n  restarts: 2\n  max_iterations: 20\n"
                                      "  seed: 3\n", yaml))
    write_yaml("ur5_tool_no_floor.yaml",
               yaml.replace("xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]",
                            "xyz_m: [0.01, -0.02, 0.15], rpy_rad: [0, 1.5707963, -0.7853982]")
               .replace("floor_z_m: 0.0", "floor_z_m: null").replace("  margin_m: 0.01\n", ""))
    write_yaml("ur5_no_collision.yaml", yaml[:yaml.index("collision:")])
    write_yaml("ur5_flow.yaml",
               "{name: ur5, urdf: ur5.urdf, base_link: base_link, tip_link: flange, "
               "ik: {solver: ur, dh: {d1: 0.089159, a2: -0.425, a3: -0.39225, d4: 0.10915, "
               "d5: 0.09465, d6: 0.0823}}, collision: {capsules: [{link: wrist_3_link, "
               "a: [0, 0, 0], b: [0, 0, 0.05], radius: 0.04}, {link: upper_arm_link, "
               "a: [0, 0, 0.13585], b: [-0.425, 0, 0.13585], radius: 0.06}]}}\n")

    urdf = re.sub(r"<!--.*?-->\n?", "", robot_file("ur5.urdf"), flags=re.S)
    write_urdf("ur5_plain.urdf", urdf)
    limit = ('\n    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" '
             'velocity="3.14"/>')
    wrist_3 = '<joint name="wrist_3_joint" type="revolute">'
    write_urdf("ur5_continuous.urdf",
               urdf.replace(wrist_3, '<joint name="wrist_3_joint" type="continuous">')
               .replace(limit + "\n  </joint>\n  <joint name=\"flange_joint\"",
                        "\n  </joint>\n  <joint name=\"flange_joint\""))
    write_urdf("ur5_prismatic.urdf",
               urdf.replace(wrist_3, '<joint name="wrist_3_joint" type="prismatic">'))
    write_urdf("ur5_mimic.urdf",
               urdf.replace(wrist_3 + "\n", wrist_3 + '\n    <mimic joint="wrist_2_joint"/>\n'))
    write_urdf("ur5_tool_link.urdf",
               urdf.replace("</robot>", '  <link name="tool0"/>\n'
                            '  <joint name="tool_joint" type="fixed">\n'
                            '    <parent link="flange"/>\n    <child link="tool0"/>\n'
                            '    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/>\n'
                            "  </joint>\n</robot>"))


def write_reach_map_seeds(sqgrasp):
    if not os.access(sqgrasp, os.X_OK):
        raise SystemExit(f"make_seeds.py: no sqgrasp CLI at {sqgrasp}; build it (make build) "
                         "or pass --sqgrasp PATH.")
    builds = {
        "ur5": ["--robot", "ur5", "--resolution", "0.5", "--radius", "1"],
        "ur5_small": ["--robot", "ur5", "--resolution", "0.5", "--radius", "0.5",
                      "--poses-per-sphere", "10", "--no-self-collision"],
        "panda": ["--robot", "panda", "--resolution", "0.5", "--radius", "1",
                  "--poses-per-sphere", "10"],
    }
    maps = {}
    with tempfile.TemporaryDirectory() as scratch:
        for name, options in builds.items():
            path = os.path.join(scratch, name + ".sqrm")
            subprocess.run([sqgrasp, "reach", "build", *options, "--threads", "1", "-o", path],
                           check=True, stdout=subprocess.DEVNULL)
            with open(path, "rb") as f:
                maps[name] = f.read()
    # The fuzzer's first byte: even reads the bytes as they are, odd rewrites
    # the checksum first.
    for name, data in maps.items():
        write_seed("reach_map", name + ".sqrm", b"\x00" + data)
        write_seed("reach_map", name + "_checksummed.sqrm", b"\x01" + data)
    small = maps["ur5_small"]
    for cut in (20, 60, 100, len(small) // 2, len(small) - 9):
        write_seed("reach_map", f"ur5_small_cut{cut}.sqrm", b"\x01" + small[:cut])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sqgrasp", default=os.path.join(ROOT, "build", "bin", "sqgrasp"),
                        help="the sqgrasp CLI that builds the reachability map seeds")
    args = parser.parse_args()
    write_cloud_seeds()
    write_robot_seeds()
    write_reach_map_seeds(args.sqgrasp)


if __name__ == "__main__":
    main()
