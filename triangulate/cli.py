"""``circumspect triangulate`` and ``circumspect voronoi``."""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from predicates import pointio

from ._api import METHODS, delaunay
from .voronoi import voronoi

OUTPUT_SUFFIXES = (".npy", ".npz", ".json", ".ele")


def register(subparsers) -> None:
    """Add the ``triangulate`` and ``voronoi`` subcommands to ``subparsers``."""
    p = subparsers.add_parser(
        "triangulate", help="exact Delaunay triangulation of a point file",
        description="Exact Delaunay triangulation of the points in INPUT "
                    f"({', '.join(pointio.POINT_SUFFIXES)}), written to OUTPUT by suffix: .npy "
                    "(triangles only), .npz or .json (points, triangles, hull, duplicates), .ele "
                    "(Triangle's format, plus OUTPUT's .node unless that is INPUT). Triangle indices "
                    "are 0-based input rows (in .ele, numbered like the input .node). Exit status: 0 "
                    "done, 2 unusable input.")
    p.add_argument("input", metavar="INPUT", help="point file")
    p.add_argument("-o", "--output", required=True, metavar="OUTPUT", help="triangle file to write")
    p.add_argument("--method", choices=METHODS, default="dc",
                   help="dc: divide and conquer (default); incremental: insertion with flips")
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


def run_triangulate(args) -> int:
    """Read, triangulate, write; return the exit status."""
    suffix = os.path.splitext(args.output)[1].lower()
    if suffix not in OUTPUT_SUFFIXES:
        return _fail("triangulate", f"{args.output}: unsupported output type {suffix!r}; "
                                    f"use one of {', '.join(OUTPUT_SUFFIXES)}")
    try:
        points = pointio.read_points(args.input)
        tri = delaunay(points, method=args.method)
    except ValueError as exc:
        return _fail("triangulate", str(exc))
    written = [args.output]
    try:
        if suffix == ".npy":
            pointio.write_triangles(args.output, tri.triangles)
        elif suffix == ".ele":
            node = os.path.splitext(args.output)[0] + ".node"
            same_as_input = os.path.exists(node) and os.path.samefile(node, args.input)
            first = pointio.node_first_index(args.input) if args.input.lower().endswith(".node") else 0
            pointio.write_triangles(args.output, tri.triangles, first_index=first,
                                    points=None if same_as_input else tri.points)
            if not same_as_input:
                written.append(node)
        elif suffix == ".npz":
            np.savez(args.output, points=tri.points, triangles=tri.triangles, hull=tri.hull,
                     duplicates=np.asarray(sorted(tri.duplicates.items()), dtype=np.int64).reshape(-1, 2))
        else:
            with open(args.output, "w", encoding="utf-8") as handle:
                json.dump({"method": tri.method, "points": tri.points.tolist(),
                           "triangles": tri.triangles.tolist(), "hull": tri.hull.tolist(),
                           "duplicates": sorted(tri.duplicates.items())}, handle)
                handle.write("\n")
    except (OSError, ValueError) as exc:
        return _fail("triangulate", f"{args.output}: cannot write: {exc}")
    print(f"{len(tri.points)} points ({len(tri.duplicates)} duplicates merged), method {tri.method}: "
          f"{len(tri.triangles)} triangles, hull of {len(tri.hull)} vertices -> {', '.join(written)}")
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
