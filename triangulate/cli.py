"""``circumspect triangulate`` and ``circumspect voronoi``."""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from predicates import pointio, pointio3d, polyio

from ._api import METHODS, delaunay
from .constrained import DOMAINS, constrained
from .voronoi import voronoi

OUTPUT_SUFFIXES = (".npy", ".npz", ".json", ".ele")
FORMATS = {"ele": ".ele", "json": ".json"}


def register(subparsers) -> None:
    """Add the ``triangulate`` and ``voronoi`` subcommands to ``subparsers``."""
    p = subparsers.add_parser(
        "triangulate", help="exact Delaunay triangulation of a point file, or exact constrained "
                            "Delaunay triangulation of a .poly/.edg file",
        description="Exact Delaunay triangulation of the points in INPUT "
                    f"({', '.join(pointio.POINT_SUFFIXES)}; 2-D points give triangles, 3-D points "
                    "tetrahedra), or with --poly the exact constrained Delaunay triangulation of a "
                    f"planar straight-line graph ({', '.join(polyio.PSLG_SUFFIXES)}: points, "
                    "segments, hole seeds; Triangle's -p domain, or -c with --domain hull). Written "
                    "to OUTPUT by suffix: .npy (triangles or tetrahedra only), .npz or .json "
                    "(points, simplices, hull, duplicates; with --poly also segment chains, holes, "
                    "domain), .ele (Triangle's or TetGen's format, plus OUTPUT's .node unless that "
                    "is INPUT). With --poly and no -o, Triangle's names: FILE.1.node and FILE.1.ele "
                    "(--format json: FILE.1.json). Indices are 0-based input rows (in .ele, numbered "
                    "like the input). Exit status: 0 done, 2 unusable input.")
    p.add_argument("input", metavar="INPUT", nargs="?", help="point file")
    p.add_argument("--poly", metavar="FILE", help="a PSLG to triangulate (.poly, .edg or .node)")
    p.add_argument("-o", "--output", metavar="OUTPUT", help="file to write (required with INPUT)")
    p.add_argument("--method", choices=METHODS, default="dc",
                   help="dc: divide and conquer (default); compiled: the same, compiled, on two "
                        "cores (the fastest); incremental: insertion with flips; "
                        "vectorized: rounds over arrays (for 3-D points: auto, incremental3d, "
                        "vectorized3d; with --poly: the point set's builder)")
    p.add_argument("--domain", choices=DOMAINS, default="segments",
                   help="with --poly: segments (Triangle's -p, the default) or hull (-c)")
    p.add_argument("--format", choices=sorted(FORMATS), default=None,
                   help="with --poly and no -o: ele (FILE.1.node and FILE.1.ele, the default) or json")
    p.set_defaults(func=run_triangulate)

    v = subparsers.add_parser(
        "voronoi", help="Voronoi diagram of a point file, as JSON",
        description="Voronoi diagram (dual of the exact Delaunay triangulation) of the points in "
                    "INPUT, written to OUTPUT (.json): vertices (each exact circumcenter rounded "
                    "once), cells (vertex indices counterclockwise per input point), rays "
                    "(origin vertex, direction, the two sites) and cell_rays. Exit status: 0 "
                    "done, 2 unusable input.")
    v.add_argument("input", metavar="INPUT", help="point file")
    v.add_argument("-o", "--output", required=True, metavar="OUTPUT", help="JSON file to write")
    v.set_defaults(func=run_voronoi)


def _fail(command: str, message: str) -> int:
    print(f"circumspect {command}: error: {message}", file=sys.stderr)
    return 2


def _duplicates(tri) -> list:
    return sorted(tri.duplicates.items())


def run_triangulate(args) -> int:
    """Read, triangulate, write; return the exit status."""
    if (args.input is None) == (args.poly is None):
        return _fail("triangulate", "give either INPUT (a point file) or --poly FILE (a PSLG), not both")
    if args.poly is not None:
        return _run_poly(args)
    if args.output is None:
        return _fail("triangulate", "-o OUTPUT is required with a point file")
    if args.format is not None:
        return _fail("triangulate", "--format applies to --poly without -o; give OUTPUT's suffix instead")
    suffix = os.path.splitext(args.output)[1].lower()
    if suffix not in OUTPUT_SUFFIXES:
        return _fail("triangulate", f"{args.output}: unsupported output type {suffix!r}; "
                                    f"use one of {', '.join(OUTPUT_SUFFIXES)}")
    try:
        if pointio3d.point_dimension(args.input) == 3:
            return _run_3d(args, suffix)
        points = pointio.read_points(args.input)
        tri = delaunay(points, method=args.method)
    except ValueError as exc:
        return _fail("triangulate", str(exc))
    try:
        written = _write_mesh(args.output, suffix, tri, tri.triangles, "triangles", args.input)
    except (OSError, ValueError) as exc:
        return _fail("triangulate", f"{args.output}: cannot write: {exc}")
    print(f"{len(tri.points)} points ({len(tri.duplicates)} duplicates merged), method {tri.method}: "
          f"{len(tri.triangles)} triangles, hull of {len(tri.hull)} vertices -> {', '.join(written)}")
    return 0


def _write_mesh(output, suffix, result, cells, name, source) -> list:
    """Write a Delaunay result's triangles or tetrahedra (``name``) to ``output`` by its
    suffix; returns the files written (an .ele also writes its .node unless that is the
    input, numbered like the input .node)."""
    if suffix == ".npy":
        np.save(output, cells)
        return [output]
    if suffix == ".npz":
        np.savez(output, points=result.points, **{name: cells}, hull=result.hull,
                 duplicates=np.asarray(_duplicates(result), dtype=np.int64).reshape(-1, 2))
        return [output]
    if suffix == ".json":
        _write_json(output, {"method": result.method, "points": result.points.tolist(),
                             name: cells.tolist(), "hull": result.hull.tolist(),
                             "duplicates": _duplicates(result)})
        return [output]
    node = os.path.splitext(output)[0] + ".node"
    same_as_input = _same_file(node, source)
    first = pointio.node_first_index(source) if source.lower().endswith(".node") else 0
    if cells.shape[1] == 3:
        pointio.write_triangles(output, cells, first_index=first,
                                points=None if same_as_input else result.points)
    else:
        pointio3d.write_tetrahedra(output, cells, first_index=first)
        if not same_as_input:
            _write_node3(node, result.points, first)
    return [output] if same_as_input else [output, node]


def _write_json(path, doc) -> None:
    with open(path, "w", encoding="utf-8") as handle:
        json.dump(doc, handle)
        handle.write("\n")


def _same_file(a, b) -> bool:
    return os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b)


def _run_3d(args, suffix) -> int:
    """Tetrahedralize 3-D points (``triangulate.delaunay`` on (n, 3)) and write them."""
    points = pointio3d.read_points3(args.input)
    # the 2-D choices name their 3-D counterparts: dc (the default) -> auto
    method = {"dc": "auto", "compiled": "auto", "incremental": "incremental3d",
              "vectorized": "vectorized3d"}[args.method]
    tet = delaunay(points, method=method)
    try:
        written = _write_mesh(args.output, suffix, tet, tet.simplices, "tetrahedra", args.input)
    except (OSError, ValueError) as exc:
        return _fail("triangulate", f"{args.output}: cannot write: {exc}")
    print(f"{len(tet.points)} points in 3-D ({len(tet.duplicates)} duplicates merged), method "
          f"{tet.method}: {len(tet.simplices)} tetrahedra, hull of {len(tet.hull)} triangles -> "
          f"{', '.join(written)}")
    return 0


def _write_node3(path, points, first) -> None:
    """TetGen's .node of (n, 3) points numbered from ``first`` (``repr``: every double round-trips)."""
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(f"{len(points)} 3 0 0\n")
        handle.writelines(f"{i + first} {x!r} {y!r} {z!r}\n" for i, (x, y, z) in enumerate(points.tolist()))


def _run_poly(args) -> int:
    """Constrained Delaunay triangulation of a PSLG file, written by suffix or Triangle's names."""
    if args.output is not None and args.format is not None:
        return _fail("triangulate", "--format applies without -o; give OUTPUT's suffix instead")
    stem = os.path.splitext(args.poly)[0]
    output = args.output or stem + ".1" + FORMATS[args.format or "ele"]
    suffix = os.path.splitext(output)[1].lower()
    if suffix not in OUTPUT_SUFFIXES:
        return _fail("triangulate", f"{output}: unsupported output type {suffix!r}; "
                                    f"use one of {', '.join(OUTPUT_SUFFIXES)}")
    try:
        pslg = polyio.read_pslg(args.poly)
        tri = constrained(pslg.points, pslg.segments, pslg.holes, domain=args.domain, method=args.method)
    except ValueError as exc:
        return _fail("triangulate", str(exc))
    written = [output]
    try:
        if suffix == ".npy":
            pointio.write_triangles(output, tri.triangles)
        elif suffix == ".ele":
            node = os.path.splitext(output)[0] + ".node"
            pointio.write_triangles(output, tri.triangles, first_index=pslg.first_index, points=tri.points)
            written.append(node)
        elif suffix == ".npz":
            np.savez(output, points=tri.points, triangles=tri.triangles, segments=np.asarray(tri.segments),
                     holes=tri.holes, hull=tri.hull,
                     duplicates=np.asarray(_duplicates(tri), dtype=np.int64).reshape(-1, 2))
        else:
            _write_json(output, {"method": tri.method, "domain": tri.domain, "points": tri.points.tolist(),
                                 "triangles": tri.triangles.tolist(),
                                 "segments": [c.tolist() for c in tri.segments],
                                 "holes": tri.holes.tolist(), "hull": tri.hull.tolist(),
                                 "duplicates": _duplicates(tri)})
    except (OSError, ValueError) as exc:
        return _fail("triangulate", f"{output}: cannot write: {exc}")
    print(f"{len(tri.points)} points ({len(tri.duplicates)} duplicates merged), {len(tri.segments)} "
          f"segments, {len(tri.holes)} holes, domain {tri.domain}: {len(tri.triangles)} triangles "
          f"-> {', '.join(written)}")
    return 0


def run_voronoi(args) -> int:
    """Read, build the Voronoi diagram, write JSON; return the exit status."""
    if not args.output.lower().endswith(".json"):
        return _fail("voronoi", f"{args.output}: the Voronoi diagram is written as .json")
    try:
        vor = voronoi(pointio.read_points(args.input))
    except ValueError as exc:
        return _fail("voronoi", str(exc))
    doc = {
        "points": vor.points.tolist(),
        "vertices": vor.vertices.tolist(),
        "cells": [list(c) for c in vor.cells],
        "rays": [{"origin": o, "direction": d, "sites": s} for o, d, s in
                 zip(vor.ray_origins.tolist(), vor.ray_directions.tolist(), vor.ray_sites.tolist())],
        "cell_rays": vor.cell_rays.tolist(),
        "lines": vor.lines.tolist(),
        "duplicates": sorted(vor.duplicates.items()),
    }
    try:
        with open(args.output, "w", encoding="utf-8") as handle:
            json.dump(doc, handle)
            handle.write("\n")
    except OSError as exc:
        return _fail("voronoi", f"{args.output}: cannot write: {exc}")
    print(f"{len(vor.points)} sites: {len(vor.vertices)} Voronoi vertices, {len(vor.ray_origins)} rays "
          f"-> {args.output}")
    return 0
