#!/usr/bin/env python3
"""Open3D's quadric decimation of the benchmark models, for meshwalk-simplify's bench.

For each model and ratio this runs Open3D's
`TriangleMesh.simplify_quadric_decimation(target_number_of_triangles=round(ratio * T))`
(Garland-Heckbert full collapse with optimal placement: the peer of meshwalk's
`Placement::Optimal`), single thread, timing that call only (median of --runs), and
writes the result as NAME-RATIO.obj (positions and faces) plus timings.json into the
output folder. The quality is not measured here: `cargo bench -p meshwalk-simplify
--bench versus_meshopt` loads these files and measures them with meshwalk's own
`compare`, exactly as it measures meshwalk and meshoptimizer.

Usage: tools/open3d-peer/run.sh [OUT_DIR] [--models-dir DIR] [--runs N] [--models A,B]
"""

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

# Before Open3D loads: its parallel loops run on OpenMP / TBB, whose pools are sized when
# the library is loaded. Decimation itself is a serial loop, but the peer must be timed
# on one thread like meshwalk and meshoptimizer, whatever Open3D does internally.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import open3d as o3d  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
# The same models, ratios and order as crates/simplify/benches/versus_meshopt.rs.
MODELS = ["stanford-bunny", "fandisk", "rocker-arm", "spot", "beetle"]
RATIOS = [0.5, 0.25, 0.1]


def parse_obj(path):
    """Positions and triangles of an OBJ, in file order, indexed by position only.

    Open3D's own reader is not used. `o3d.io.read_triangle_mesh` hands OBJ files to
    Assimp with aiProcess_JoinIdenticalVertices always on: Assimp first makes one vertex
    per face corner, then joins corners whose position *and* normal and texture
    coordinate are equal. So vertices come out in first-use order rather than file
    order, and every UV or normal seam stays split into separate vertices (spot: 3,225
    vertices instead of its 2,930 positions; beetle: 1,254 instead of 1,148). A split
    seam is a boundary to Open3D's decimation, which then treats it with boundary
    quadrics and can open cracks there, something the geometry does not have. Building
    the mesh from the `v` and `f` records directly keeps the file's vertices, order and
    connectivity, which is also how meshwalk's compare sees the surface.
    """
    positions = []
    triangles = []
    faces = 0
    with open(path, encoding="utf-8", errors="replace") as obj:
        for number, line in enumerate(obj, start=1):
            fields = line.split()
            if not fields:
                continue
            if fields[0] == "v":
                if len(fields) < 4:
                    raise ValueError(f"{path}:{number}: a vertex needs x y z")
                positions.append([float(x) for x in fields[1:4]])
            elif fields[0] == "f":
                corners = []
                for corner in fields[1:]:
                    index = int(corner.split("/")[0])
                    # OBJ indices are 1-based; negative ones count back from the last
                    # vertex read so far.
                    index = index - 1 if index > 0 else len(positions) + index
                    if not 0 <= index < len(positions):
                        raise ValueError(
                            f"{path}:{number}: vertex index {corner} out of range"
                        )
                    corners.append(index)
                if len(corners) < 3:
                    raise ValueError(f"{path}:{number}: a face needs 3 vertices")
                faces += 1
                # Polygons as fans, as meshwalk's OBJ loader triangulates convex ones.
                for i in range(1, len(corners) - 1):
                    triangles.append([corners[0], corners[i], corners[i + 1]])
    return (
        np.asarray(positions, dtype=np.float64).reshape(-1, 3),
        np.asarray(triangles, dtype=np.int32).reshape(-1, 3),
        faces,
    )


def target_triangles(ratio, triangles):
    """The bench's target: `(f64::from(ratio_f32) * T).round()`.

    The bench's ratios are f32, so 0.1 is 0.100000001490116...; Rust rounds halves away
    from zero while Python's round() rounds them to even. Mirroring both keeps the two
    targets equal, which the bench checks.
    """
    return int(math.floor(float(np.float32(ratio)) * triangles + 0.5))


def write_obj(path, mesh, header):
    vertices = np.asarray(mesh.vertices)
    triangles = np.asarray(mesh.triangles) + 1
    # Written to a temporary name and renamed, so that a run that stops half-way does
    # not leave a truncated model for the bench to measure.
    partial = path.with_suffix(".obj.partial")
    with open(partial, "w", encoding="utf-8") as obj:
        obj.write(header)
        # 17 significant digits: Open3D works in f64 and moves vertices to new places,
        # and those places are what is measured, so no rounding on the way out.
        obj.writelines(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in vertices)
        obj.writelines(f"f {a} {b} {c}\n" for a, b, c in triangles)
    partial.replace(path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "out",
        nargs="?",
        type=Path,
        default=REPO / "target" / "open3d-peer",
        help="output folder (default: target/open3d-peer in the repository)",
    )
    parser.add_argument(
        "--models-dir",
        type=Path,
        default=REPO.parent / "shared" / "models",
        help="folder holding NAME.obj (default: ../shared/models beside the repository)",
    )
    parser.add_argument(
        "--models",
        default=",".join(MODELS),
        help="comma-separated model names (default: %(default)s)",
    )
    parser.add_argument(
        "--runs", type=int, default=5, help="timed runs per case (default: 5)"
    )
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be at least 1")

    # Single thread, where this Open3D lets us say so (set_max_threads is recent).
    if hasattr(o3d.utility, "set_max_threads"):
        o3d.utility.set_max_threads(1)
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Warning)

    args.out.mkdir(parents=True, exist_ok=True)
    timings_path = args.out / "timings.json"
    # The bench takes timings.json as the sign of a complete set: remove the old one
    # first, so that a run that fails half-way leaves no mixture of old and new.
    timings_path.unlink(missing_ok=True)

    results = []
    missing = []
    for name in [m for m in args.models.split(",") if m]:
        path = args.models_dir / f"{name}.obj"
        if not path.is_file():
            print(f"open3d-peer: skipping {name}: {path} not found", file=sys.stderr)
            missing.append(name)
            continue
        positions, triangles, faces = parse_obj(path)
        mesh = o3d.geometry.TriangleMesh(
            o3d.utility.Vector3dVector(positions),
            o3d.utility.Vector3iVector(triangles),
        )
        # Nothing may be merged, dropped or added between the file and Open3D.
        if len(mesh.triangles) != len(triangles) or len(mesh.vertices) != len(
            positions
        ):
            sys.exit(
                f"open3d-peer: {path}: Open3D holds {len(mesh.vertices)} vertices and "
                f"{len(mesh.triangles)} triangles, the file {len(positions)} and "
                f"{len(triangles)} ({faces} faces)"
            )
        input_edge_manifold = mesh.is_edge_manifold(allow_boundary_edges=True)
        for ratio in RATIOS:
            target = target_triangles(ratio, len(triangles))
            times = []
            simplified = None
            for _ in range(args.runs):
                start = time.perf_counter()
                result = mesh.simplify_quadric_decimation(
                    target_number_of_triangles=target
                )
                times.append((time.perf_counter() - start) * 1e3)
                # Decimation is deterministic (ordered queue, no randomness); a
                # difference between runs would make the timed runs incomparable.
                if simplified is not None and len(result.triangles) != len(
                    simplified.triangles
                ):
                    sys.exit(
                        f"open3d-peer: {name} {ratio}: runs gave "
                        f"{len(simplified.triangles)} and {len(result.triangles)} "
                        "triangles"
                    )
                simplified = result
            ms = statistics.median(times)
            percent = round(ratio * 100)
            out = args.out / f"{name}-{percent}.obj"
            write_obj(
                out,
                simplified,
                f"# {name}.obj, Open3D {o3d.__version__} "
                f"simplify_quadric_decimation(target_number_of_triangles={target})\n",
            )
            referenced = np.unique(np.asarray(simplified.triangles)).size
            row = {
                "model": name,
                "ratio": ratio,
                "target": target,
                "triangles": len(simplified.triangles),
                "ms": round(ms, 3),
                "input_triangles": len(triangles),
                "input_vertices": len(positions),
                "vertices": len(simplified.vertices),
                "referenced_vertices": int(referenced),
                # Open3D refuses only collapses that flip a normal: it has no link
                # condition, so its output may be non-manifold where the input was not.
                "input_edge_manifold": input_edge_manifold,
                "edge_manifold": simplified.is_edge_manifold(allow_boundary_edges=True),
                "vertex_manifold": simplified.is_vertex_manifold(),
                "file": out.name,
            }
            results.append(row)
            print(
                f"{name:>15} {percent:>3} %: {row['triangles']:>6} triangles "
                f"(target {target}), {row['vertices']} vertices, {ms:8.2f} ms"
                + ("" if row["edge_manifold"] else ", not edge-manifold")
            )

    if not results:
        sys.exit(
            f"open3d-peer: none of the models found in {args.models_dir} "
            f"({', '.join(missing)})"
        )
    summary = {
        "open3d_version": o3d.__version__,
        "runs": args.runs,
        "threads": 1,
        "results": results,
    }
    partial = timings_path.with_suffix(".json.partial")
    partial.write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    partial.replace(timings_path)
    print(f"open3d-peer: wrote {len(results)} models and {timings_path}")


if __name__ == "__main__":
    main()
