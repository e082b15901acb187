#!/usr/bin/python3
"""Writes the fuzz corpus of vtkShapeSimMeshReader into Testing/Fuzz/corpus/<fmt>/.

Deterministic (one seeded random.Random per format): running it again gives
byte-identical files. Three kinds of input per format:
  clean-*    small closed meshes (box, icosphere, torus, 1000-gon prism) in every
             encoding of the format the reader handles;
  hostile-*  the structured cases of issue 14 (declared counts against the file
             size, list counts, truncations, encodings, number syntax);
  mut-*      seeded byte mutations and truncations of the clean files.

  /usr/bin/python3 Testing/Fuzz/make_corpus.py [--out DIR]
"""

import argparse
import base64
import math
import os
import random
import shutil
import struct
import lzma
import zlib

SEED = 14  # issue 14

# ------------------------------------------------------------------ meshes


def signed_volume(points, faces):
    volume = 0.0
    for face in faces:
        a = points[face[0]]
        for k in range(1, len(face) - 1):
            b, c = points[face[k]], points[face[k + 1]]
            volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                       a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0
    return volume


def outward(points, faces):
    if signed_volume(points, faces) < 0:
        faces = [list(reversed(f)) for f in faces]
    assert signed_volume(points, faces) > 0
    return points, faces


def box():
    points = [(x, y, z) for z in (0.0, 1.5) for y in (0.0, 1.0) for x in (0.0, 2.0)]
    faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    return outward(points, faces)


def icosphere(levels):
    t = (1.0 + math.sqrt(5.0)) / 2.0
    points = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
              (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
             [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
             [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    points = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in points]
    for _ in range(levels):
        middle = {}

        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in middle:
                p = [(a + b) / 2 for a, b in zip(points[i], points[j])]
                n = math.sqrt(sum(x * x for x in p))
                points.append(tuple(x / n for x in p))
                middle[key] = len(points) - 1
            return middle[key]

        new_faces = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        faces = new_faces
    return outward(points, faces)


def torus(nu=12, nv=8, big=2.0, small=0.6):
    points = []
    for i in range(nu):
        u = 2 * math.pi * i / nu
        for j in range(nv):
            v = 2 * math.pi * j / nv
            r = big + small * math.cos(v)
            points.append((r * math.cos(u), r * math.sin(u), small * math.sin(v)))
    faces = []
    for i in range(nu):
        for j in range(nv):
            a = i * nv + j
            b = ((i + 1) % nu) * nv + j
            c = ((i + 1) % nu) * nv + (j + 1) % nv
            d = i * nv + (j + 1) % nv
            faces.append([a, b, c, d])
    return outward(points, faces)


def prism(n=1000):
    """A closed prism whose caps are single n-gons."""
    points = []
    for z in (0.0, 1.0):
        for i in range(n):
            a = 2 * math.pi * i / n
            points.append((math.cos(a), math.sin(a), z))
    faces = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]
    for i in range(n):
        j = (i + 1) % n
        faces.append([i, j, n + j, n + i])
    return outward(points, faces)


def triangulated(mesh):
    points, faces = mesh
    tris = []
    for f in faces:
        for k in range(1, len(f) - 1):
            tris.append([f[0], f[k], f[k + 1]])
    return points, tris


def num(x):
    return repr(float(x))


# ------------------------------------------------------------------ writers


def stl_ascii(mesh, name="shape"):
    points, faces = triangulated(mesh)
    out = ["solid " + name]
    for f in faces:
        out += ["  facet normal 0 0 0", "    outer loop"]
        out += ["      vertex %s %s %s" % tuple(num(c) for c in points[i]) for i in f]
        out += ["    endloop", "  endfacet"]
    out.append("endsolid " + name)
    return ("\n".join(out) + "\n").encode()


def stl_binary(mesh, header=b"binary STL written by make_corpus.py", count=None):
    points, faces = triangulated(mesh)
    body = b"".join(
        struct.pack("<12f", 0, 0, 0, *(c for i in f for c in points[i])) + b"\0\0" for f in faces)
    return header.ljust(80, b" ")[:80] + struct.pack(
        "<I", len(faces) if count is None else count) + body


def obj(mesh, extras=False, newline="\n"):
    points, faces = mesh
    out = ["# OBJ written by make_corpus.py", "o shape"]
    out += ["v %s %s %s" % tuple(num(c) for c in p) for p in points]
    if extras:
        out += ["vt 0 0", "vn 0 0 1", "s off", "usemtl none", "g group"]
        out += ["f " + " ".join("%d/1/1" % (i + 1) for i in f) for f in faces]
    else:
        out += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    return (newline.join(out) + newline).encode()


def obj_relative(mesh):
    """Every face written right after its vertices would be; negative indices."""
    points, faces = mesh
    out = ["v %s %s %s" % tuple(num(c) for c in p) for p in points]
    n = len(points)
    out += ["f " + " ".join(str(i - n) for i in f) for f in faces]
    return ("\n".join(out) + "\n").encode()


def off_ascii(mesh, keyword="OFF", comments=False):
    points, faces = mesh
    out = [keyword]
    if comments:
        out.append("# written by make_corpus.py")
    out.append("%d %d 0" % (len(points), len(faces)))
    out += ["%s %s %s" % tuple(num(c) for c in p) for p in points]
    out += [" ".join(str(x) for x in [len(f)] + f) for f in faces]
    return ("\n".join(out) + "\n").encode()


def off_binary(mesh, counts=None, valence=None):
    points, faces = mesh
    nv, nf = counts if counts else (len(points), len(faces))
    data = b"OFF BINARY\n" + struct.pack(">iii", nv, nf, 0)
    data += b"".join(struct.pack(">3f", *p) for p in points)
    for f in faces:
        data += struct.pack(">i", len(f) if valence is None else valence)
        data += struct.pack(">%di" % len(f), *f) + struct.pack(">i", 0)
    return data


PLY_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
PLY_PACK = {"float": "f", "double": "d", "uchar": "B", "char": "b", "int": "i", "uint": "I",
            "short": "h", "ushort": "H"}


def ply(mesh, fmt="ascii", coord="float", count_type="uchar", index_type="int",
        face_first=False, comment=None, counts=None, list_counts=None, extra_vertex_props=False):
    """list_counts: per-face list count to write instead of the true one."""
    points, faces = mesh
    nv, nf = counts if counts else (len(points), len(faces))
    vertex = ["element vertex %d" % nv] + ["property %s %s" % (coord, a) for a in "xyz"]
    if extra_vertex_props:
        vertex += ["property uchar red", "property uchar green", "property uchar blue"]
    face = ["element face %d" % nf, "property list %s %s vertex_indices" % (count_type, index_type)]
    header = ["ply", "format %s 1.0" % fmt, "comment written by make_corpus.py"]
    if comment:
        header.append("comment " + comment)
    header += (face + vertex) if face_first else (vertex + face)
    header.append("end_header")
    data = ("\n".join(header) + "\n").encode()
    counts_out = list_counts if list_counts is not None else [len(f) for f in faces]
    colour = [200, 100, 50] if extra_vertex_props else []
    if fmt == "ascii":
        rows_v = [" ".join([num(c) for c in p] + [str(c) for c in colour]) for p in points]
        rows_f = [" ".join([str(n)] + [str(i) for i in f]) for n, f in zip(counts_out, faces)]
        rows = (rows_f + rows_v) if face_first else (rows_v + rows_f)
        return data + ("\n".join(rows) + "\n").encode()
    e = PLY_FORMATS[fmt]
    body_v = b"".join(
        struct.pack(e + PLY_PACK[coord] * 3, *p) + bytes(colour) for p in points)
    body_f = b""
    for n, f in zip(counts_out, faces):
        body_f += struct.pack(e + PLY_PACK[count_type], n)
        body_f += struct.pack(e + PLY_PACK[index_type] * len(f), *f)
    return data + ((body_f + body_v) if face_first else (body_v + body_f))


def cells(faces):
    connectivity, offsets = [], []
    for f in faces:
        connectivity += f
        offsets.append(len(connectivity))
    return connectivity, offsets


def vtk_legacy(mesh, binary=False, version="4.2", coord="float", points_kw="POINTS",
               polygons_size=None, polygons_count=None, points_count=None):
    points, faces = mesh
    out = ("# vtk DataFile Version %s\nwritten by make_corpus.py\n%s\nDATASET POLYDATA\n" %
           (version, "BINARY" if binary else "ASCII")).encode()
    npts = len(points) if points_count is None else points_count
    out += ("%s %s %s\n" % (points_kw, npts, coord)).encode()
    if binary:
        out += b"".join(struct.pack(">3" + PLY_PACK[coord], *p) for p in points) + b"\n"
    else:
        out += ("\n".join(" ".join(num(c) for c in p) for p in points) + "\n").encode()
    if version == "5.1":
        connectivity, offsets = cells(faces)
        offsets = [0] + offsets
        nc = len(offsets) if polygons_count is None else polygons_count
        size = len(connectivity) if polygons_size is None else polygons_size
        out += ("POLYGONS %d %d\n" % (nc, size)).encode()
        for label, values in (("OFFSETS", offsets), ("CONNECTIVITY", connectivity)):
            out += ("%s vtktypeint64\n" % label).encode()
            if binary:
                out += struct.pack(">%dq" % len(values), *values) + b"\n"
            else:
                out += (" ".join(str(v) for v in values) + "\n").encode()
        return out
    size = sum(len(f) + 1 for f in faces) if polygons_size is None else polygons_size
    nc = len(faces) if polygons_count is None else polygons_count
    out += ("POLYGONS %d %d\n" % (nc, size)).encode()
    if binary:
        out += b"".join(struct.pack(">%di" % (len(f) + 1), len(f), *f) for f in faces) + b"\n"
    else:
        out += ("\n".join(" ".join(str(x) for x in [len(f)] + f) for f in faces) + "\n").encode()
    return out


def vtp_legacy_55(mesh, *args, **kwargs):
    return vtk_legacy(mesh, *args, **kwargs)


def vtp(mesh, encoding="ascii", header_type="UInt32", points_attr=None, points_text=None,
        points_header=None, number_of_points=None, compress=False):
    """encoding: ascii, binary (inline base64) or appended (raw).
    points_text replaces the Points array's text; points_header replaces the byte
    count at the head of its binary block."""
    points, faces = mesh
    connectivity, offsets = cells(faces)
    arrays = [("Points", "Float32", 3, "f", [c for p in points for c in p]),
              ("connectivity", "Int32", 1, "i", connectivity),
              ("offsets", "Int32", 1, "i", offsets)]
    h = "I" if header_type == "UInt32" else "Q"
    appended = b""
    elements = {}
    for name, vtype, ncomp, code, values in arrays:
        raw = struct.pack("<%d%s" % (len(values), code), *values)
        attrs = 'type="%s" Name="%s" NumberOfComponents="%d"' % (vtype, name, ncomp)
        if encoding == "ascii":
            text = " ".join(num(v) if code == "f" else str(v) for v in values)
            if name == "Points" and points_text is not None:
                text = points_text
            elements[name] = '<DataArray %s format="ascii">%s</DataArray>' % (attrs, text)
            continue
        if compress:
            packed = lzma.compress(raw) if compress == "lzma" else zlib.compress(raw, 9)
            head = struct.pack("<" + h * 4, 1, len(raw), len(raw), len(packed))
            block = (head, packed)
        else:
            size = len(raw) if (name != "Points" or points_header is None) else points_header
            block = (b"", struct.pack("<" + h, size) + raw)
        if encoding == "binary":
            text = base64.b64encode(block[0]).decode() + base64.b64encode(block[1]).decode()
            if name == "Points" and points_text is not None:
                text = points_text
            elements[name] = '<DataArray %s format="binary">%s</DataArray>' % (attrs, text)
        else:
            elements[name] = '<DataArray %s format="appended" offset="%d"/>' % (attrs,
                                                                                 len(appended))
            appended += block[0] + block[1]
    npts = str(len(points)) if number_of_points is None else number_of_points
    compressor = (' compressor="vtkLZMADataCompressor"' if compress == "lzma" else
                  ' compressor="vtkZLibDataCompressor"' if compress else "")
    text = ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" '
            'byte_order="LittleEndian" header_type="%s"%s>\n<PolyData>\n'
            '<Piece NumberOfPoints=%s NumberOfVerts="0" NumberOfLines="0" '
            'NumberOfStrips="0" NumberOfPolys="%d">\n' %
            (header_type, compressor, npts if npts.startswith(("'", '"')) else '"%s"' % npts,
             len(faces)))
    if points_attr:
        text = text.replace("<Piece ", "<Piece %s " % points_attr)
    text += "<Points>%s</Points>\n<Polys>%s%s</Polys>\n</Piece>\n</PolyData>\n" % (
        elements["Points"], elements["connectivity"], elements["offsets"])
    data = text.encode()
    if encoding == "appended":
        data += b'<AppendedData encoding="raw">\n_' + appended + b"\n</AppendedData>\n"
    return data + b"</VTKFile>\n"


# ------------------------------------------------------------------ mutations


def mutate(rng, data):
    data = bytearray(data)
    kind = rng.choice(["flip", "flip", "byte", "insert", "delete", "duplicate", "digits",
                       "truncate"])
    if kind == "flip":
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
    elif kind == "byte":
        for _ in range(rng.randint(1, 4)):
            data[rng.randrange(len(data))] = rng.choice([0, 0xff, 0x7f, 0x80, ord("9"), ord("-"),
                                                         ord("\n"), ord(" "), ord(".")])
    elif kind == "insert":
        i = rng.randrange(len(data))
        data[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
    elif kind == "delete":
        i = rng.randrange(len(data))
        del data[i:i + rng.randint(1, 64)]
    elif kind == "duplicate":
        i = rng.randrange(len(data))
        j = min(len(data), i + rng.randint(1, 256))
        data[j:j] = data[i:j]
    elif kind == "digits":
        # Replace one run of digits with a large or signed number.
        starts = [i for i in range(len(data)) if chr(data[i]).isdigit() and
                  (i == 0 or not chr(data[i - 1]).isdigit())]
        if starts:
            i = rng.choice(starts)
            j = i
            while j < len(data) and chr(data[j]).isdigit():
                j += 1
            data[i:j] = rng.choice([b"4294967295", b"2147483647", b"1000000000", b"-1",
                                    b"99999999999999999999", b"0", b"65536"])
    else:
        data = data[:rng.randrange(1, len(data))]
    return bytes(data), kind


def add_mutants(files, rng, fmt, sources, count):
    for n in range(count):
        base = rng.choice(sources)
        data, kind = mutate(rng, files[base])
        stem = base.rsplit(".", 1)[0].replace("clean-", "")
        files["mut-%03d-%s-%s.%s" % (n, kind, stem, fmt)] = data


def truncations(files, name, offsets):
    data = files[name]
    stem = name.rsplit(".", 1)[0].replace("clean-", "")
    ext = name.rsplit(".", 1)[1]
    for offset in offsets:
        cut = offset if offset > 0 else len(data) + offset
        files["hostile-truncated-%s-at-%d.%s" % (stem, cut, ext)] = data[:cut]


# ------------------------------------------------------------------ formats


def corpus_stl(rng):
    f = {}
    b, s, t = box(), icosphere(1), torus()
    f["clean-box-ascii.stl"] = stl_ascii(b)
    f["clean-sphere-ascii.stl"] = stl_ascii(s)
    f["clean-box-binary.stl"] = stl_binary(b)
    f["clean-torus-binary.stl"] = stl_binary(t)
    f["clean-box-binary-solid-header.stl"] = stl_binary(b, header=b"solid but binary")
    f["clean-box-ascii-crlf.stl"] = stl_ascii(b).replace(b"\n", b"\r\n")
    f["hostile-count-4e9.stl"] = stl_binary(b, count=4000000000)
    f["hostile-count-2pow32-1.stl"] = stl_binary(b, count=2**32 - 1)
    f["hostile-count-one-too-many.stl"] = stl_binary(b, count=13)
    f["hostile-count-zero.stl"] = stl_binary(b, count=0)[:84]
    f["hostile-header-only-83.stl"] = stl_binary(b)[:83]
    truncations(f, "clean-box-binary.stl", [-1, 84, 100, 134, 333])
    truncations(f, "clean-box-ascii.stl", [-1, 5, 200, 777])
    text = stl_ascii(b).decode()
    f["hostile-ascii-1..0.stl"] = text.replace("vertex 0.0", "vertex 1..0", 1).encode()
    f["hostile-ascii-nan.stl"] = text.replace("vertex 0.0", "vertex nan", 1).encode()
    f["hostile-ascii-inf.stl"] = text.replace("vertex 0.0", "vertex -inf", 1).encode()
    f["hostile-ascii-1e999.stl"] = text.replace("vertex 0.0", "vertex 1e999", 1).encode()
    f["hostile-ascii-hex-float.stl"] = text.replace("vertex 0.0", "vertex 0x1p3", 1).encode()
    f["hostile-ascii-two-coords.stl"] = text.replace("vertex 0.0 0.0 0.0", "vertex 0 0", 1).encode()
    f["hostile-ascii-nested-facet.stl"] = text.replace("endfacet", "facet", 1).encode()
    f["hostile-ascii-no-vertices.stl"] = b"solid x\nfacet normal 0 0 1\nouter loop\nendloop\nendfacet\nendsolid\n"
    f["hostile-ascii-1000-vertex-facet.stl"] = (
        b"solid x\nfacet normal 0 0 1\nouter loop\n" +
        b"".join(b"vertex %d %d 0\n" % (i % 31, i // 31) for i in range(1000)) +
        b"endloop\nendfacet\nendsolid\n")
    nan = struct.pack("<f", float("nan"))
    data = bytearray(stl_binary(b))
    data[84 + 12:84 + 16] = nan
    f["hostile-binary-nan.stl"] = bytes(data)
    f["hostile-solid-only.stl"] = b"solid"
    f["hostile-nul-bytes.stl"] = b"\0" * 200
    add_mutants(f, rng, "stl", [k for k in f if k.startswith("clean-") and "prism" not in k], 30)
    return f


def corpus_obj(rng):
    f = {}
    b, s, t = box(), icosphere(1), torus()
    f["clean-box.obj"] = obj(b)
    f["clean-sphere.obj"] = obj(s)
    f["clean-torus-extras.obj"] = obj(t, extras=True)
    f["clean-box-relative.obj"] = obj_relative(b)
    f["clean-prism-1000gon.obj"] = obj(prism())
    text = obj(b)
    f["hostile-utf8-bom.obj"] = b"\xef\xbb\xbf" + text
    f["hostile-utf16le-bom.obj"] = text.decode().encode("utf-16-le").join([b"\xff\xfe", b""])
    f["hostile-utf16be-bom.obj"] = text.decode().encode("utf-16-be").join([b"\xfe\xff", b""])
    f["hostile-crlf.obj"] = obj(b, newline="\r\n")
    f["hostile-cr-only.obj"] = obj(b, newline="\r")
    f["hostile-index-0.obj"] = text.replace(b"f 1 ", b"f 0 ", 1)
    f["hostile-index-huge.obj"] = text.replace(b"f 1 ", b"f 4294967297 ", 1)
    f["hostile-index-llong-max.obj"] = text.replace(b"f 1 ", b"f 9223372036854775807 ", 1)
    f["hostile-index-llong-min.obj"] = text.replace(b"f 1 ", b"f -9223372036854775808 ", 1)
    f["hostile-index-overflow.obj"] = text.replace(b"f 1 ", b"f 99999999999999999999999 ", 1)
    f["hostile-index-negative-before-first.obj"] = text.replace(b"f 1 ", b"f -9 ", 1)
    f["hostile-index-slashes.obj"] = text.replace(b"f 1 ", b"f 1//// ", 1)
    f["hostile-index-empty-before-slash.obj"] = text.replace(b"f 1 ", b"f /1 ", 1)
    f["hostile-coordinate-1..0.obj"] = text.replace(b"v 0.0", b"v 1..0", 1)
    f["hostile-coordinate-nan.obj"] = text.replace(b"v 0.0", b"v nan", 1)
    f["hostile-coordinate-missing.obj"] = text.replace(b"v 0.0 0.0 0.0", b"v 0.0", 1)
    f["hostile-two-vertex-face.obj"] = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"
    f["hostile-lines-only.obj"] = b"v 0 0 0\nv 1 0 0\nl 1 2\n"
    f["hostile-face-before-vertices.obj"] = b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
    f["hostile-20000-index-face.obj"] = (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf " +
                                          b" ".join(b"%d" % (1 + i % 3) for i in range(20000)) +
                                          b"\n")
    f["hostile-nul-in-line.obj"] = text.replace(b"v 0.0", b"v\x000.0", 1)
    f["hostile-long-line.obj"] = b"# " + b"x" * 50000 + b"\n" + text
    f["hostile-no-newline.obj"] = text.rstrip(b"\n")
    truncations(f, "clean-box.obj", [-1, 1, 50, 150])
    add_mutants(f, rng, "obj", [k for k in f if k.startswith("clean-") and "prism" not in k], 35)
    return f


def corpus_off(rng):
    f = {}
    b, s, t = box(), icosphere(1), torus()
    f["clean-box.off"] = off_ascii(b)
    f["clean-sphere-comments.off"] = off_ascii(s, comments=True)
    f["clean-torus.off"] = off_ascii(t)
    f["clean-box-binary.off"] = off_binary(b)
    f["clean-torus-binary.off"] = off_binary(t)
    f["clean-prism-1000gon.off"] = off_ascii(prism())
    text = off_ascii(b)
    f["hostile-4OFF.off"] = b"4" + text
    f["hostile-4OFF-with-w.off"] = off_ascii(b, keyword="4OFF").replace(b".0\n", b".0 1.0\n")
    f["hostile-nOFF.off"] = b"nOFF\n3\n" + text[4:]
    f["hostile-STCNOFF.off"] = b"STCNOFF\n" + text[4:]
    f["hostile-binary-in-comment.off"] = b"OFF\n# OFF BINARY\n" + text[4:]
    f["hostile-binary-in-comment-counts.off"] = b"# OFF BINARY\nOFF\n" + text[4:]
    f["hostile-counts-1e10.off"] = b"OFF\n10000000000 6 0\n" + text.split(b"\n", 2)[2]
    f["hostile-faces-1e10.off"] = b"OFF\n8 10000000000 0\n" + text.split(b"\n", 2)[2]
    f["hostile-counts-negative.off"] = b"OFF\n-8 6 0\n" + text.split(b"\n", 2)[2]
    f["hostile-counts-int-max.off"] = b"OFF\n2147483647 2147483647 0\n" + text.split(b"\n", 2)[2]
    f["hostile-counts-on-keyword-line.off"] = b"OFF 8 6 0\n" + text.split(b"\n", 2)[2]
    f["hostile-face-valence-1e9.off"] = text.replace(b"\n4 ", b"\n1000000000 ", 1)
    f["hostile-face-valence-2.off"] = text.replace(b"\n4 0 ", b"\n2 0 ", 1)
    f["hostile-face-index-out-of-range.off"] = text.replace(b"\n4 0 ", b"\n4 8 ", 1)
    f["hostile-coordinate-1..0.off"] = text.replace(b"\n0.0 ", b"\n1..0 ", 1)
    f["hostile-coordinate-nan.off"] = text.replace(b"\n0.0 ", b"\nnan ", 1)
    f["hostile-comment-mid-line.off"] = text.replace(b"\n4 0 ", b"\n4 # comment\n0 ", 1)
    f["hostile-hash-only-lines.off"] = b"OFF\n#\n#\n#\n" + text[4:]
    f["hostile-binary-counts-int-max.off"] = off_binary(b, counts=(2**31 - 1, 2**31 - 1))
    f["hostile-binary-counts-negative.off"] = off_binary(b, counts=(-1, -1))
    f["hostile-binary-more-faces.off"] = off_binary(b, counts=(8, 7))
    f["hostile-binary-valence-1e9.off"] = off_binary(b, valence=1000000000)
    f["hostile-binary-valence-negative.off"] = off_binary(b, valence=-1)
    f["hostile-binary-valence-2.off"] = off_binary(b, valence=2)
    f["hostile-binary-header-only.off"] = b"OFF BINARY\n"
    f["hostile-keyword-only.off"] = b"OFF\n"
    truncations(f, "clean-box.off", [-1, 3, 12, 40, 120])
    truncations(f, "clean-box-binary.off", [-1, 20, 30, 120])
    add_mutants(f, rng, "off", [k for k in f if k.startswith("clean-") and "prism" not in k], 35)
    return f


def corpus_ply(rng):
    f = {}
    b, s, t = box(), icosphere(1), torus()
    f["clean-box-ascii.ply"] = ply(b)
    f["clean-box-ascii-double.ply"] = ply(b, coord="double")
    f["clean-sphere-binle.ply"] = ply(s, "binary_little_endian")
    f["clean-sphere-binbe-double.ply"] = ply(s, "binary_big_endian", coord="double")
    f["clean-torus-binle-uint-colours.ply"] = ply(t, "binary_little_endian", count_type="uchar",
                                                  index_type="uint", extra_vertex_props=True)
    f["clean-torus-ascii-colours.ply"] = ply(t, extra_vertex_props=True)
    f["clean-prism-1000gon-binle.ply"] = ply(prism(), "binary_little_endian", count_type="ushort")
    f["clean-prism-1000gon-ascii.ply"] = ply(prism(), count_type="int")
    ntri = len(b[1])
    # List counts of the first face (the true one is 4).
    for label, value, ctype in (("0", 0, "uchar"), ("2", 2, "uchar"), ("255", 255, "uchar"),
                                ("1000", 1000, "int"), ("1e9", 10**9, "int"), ("-1", -1, "int"),
                                ("2pow32-1", 2**32 - 1, "uint"), ("2pow31-1", 2**31 - 1, "int")):
        counts = [value] + [4] * (ntri - 1)
        f["hostile-list-count-%s-binle.ply" % label] = ply(b, "binary_little_endian",
                                                           count_type=ctype, list_counts=counts)
        f["hostile-list-count-%s-ascii.ply" % label] = ply(b, count_type=ctype, list_counts=counts)
    f["hostile-list-count-1e9-binbe.ply"] = ply(b, "binary_big_endian", count_type="int",
                                                list_counts=[10**9] * ntri)
    f["hostile-list-count-1e9-all-faces-binle.ply"] = ply(b, "binary_little_endian",
                                                          count_type="int",
                                                          list_counts=[10**9] * ntri)
    f["hostile-face-before-vertex-ascii.ply"] = ply(b, face_first=True)
    f["hostile-face-before-vertex-binle.ply"] = ply(b, "binary_little_endian", face_first=True)
    f["hostile-comment-end_header-binle.ply"] = ply(
        b, "binary_little_endian", comment="not the end_header").replace(
            b"element face 6", b"element face 1000000000")
    f["hostile-comment-end_header-ascii.ply"] = ply(b, comment="end_header here").replace(
        b"element face 6", b"element face 1000000000")
    f["hostile-comment-end_header-vertices-binle.ply"] = ply(
        b, "binary_little_endian", comment="end_header").replace(b"element vertex 8",
                                                                 b"element vertex 1000000000")
    f["hostile-vertex-count-1e9-binle.ply"] = ply(b, "binary_little_endian", counts=(10**9, 6))
    f["hostile-face-count-1e9-ascii.ply"] = ply(b, counts=(8, 10**9))
    f["hostile-vertex-count-2pow63-binle.ply"] = ply(b, "binary_little_endian",
                                                     counts=(2**63 - 1, 6))
    f["hostile-face-count-extra-binle.ply"] = ply(b, "binary_little_endian", counts=(8, 7))
    f["hostile-index-out-of-range-ascii.ply"] = ply(b).replace(b"\n4 0 ", b"\n4 99 ", 1)
    f["hostile-index-negative-binle.ply"] = ply(
        b, "binary_little_endian").replace(struct.pack("<Bi", 4, 0), struct.pack("<Bi", 4, -5), 1)
    f["hostile-ascii-1..0.ply"] = ply(b).replace(b"\n0.0 ", b"\n1..0 ", 1)
    f["hostile-ascii-nan.ply"] = ply(b).replace(b"\n0.0 ", b"\nnan ", 1)
    f["hostile-binary-nan.ply"] = ply(b, "binary_little_endian").replace(
        struct.pack("<3f", 0, 0, 0), struct.pack("<3f", float("nan"), 0, 0), 1)
    f["hostile-no-end_header.ply"] = b"ply\nformat ascii 1.0\nelement vertex 3\n"
    f["hostile-magic-only.ply"] = b"ply"
    f["hostile-unknown-format.ply"] = ply(b).replace(b"format ascii", b"format utf8", 1)
    f["hostile-unknown-type.ply"] = ply(b).replace(b"property float x", b"property quad x", 1)
    f["hostile-list-coordinates.ply"] = ply(b).replace(b"property float x",
                                                       b"property list uchar float x", 1)
    f["hostile-no-x.ply"] = ply(b).replace(b"property float x", b"property float w", 1)
    f["hostile-property-before-element.ply"] = ply(b).replace(
        b"comment written", b"property float q\ncomment written", 1)
    f["hostile-many-elements.ply"] = ply(b).replace(
        b"end_header", b"".join(b"element e%d 0\n" % i for i in range(2000)) + b"end_header")
    f["hostile-many-properties.ply"] = ply(b, "binary_little_endian").replace(
        b"element face", b"".join(b"property uchar p%d\n" % i for i in range(2000)) +
        b"element face").replace(b"element vertex 8", b"element vertex 1")
    f["hostile-long-name.ply"] = ply(b).replace(b"vertex_indices", b"v" * 20000)
    f["hostile-crlf-header-binle.ply"] = ply(b, "binary_little_endian").replace(
        b"\n", b"\r\n", 9)
    truncations(f, "clean-sphere-binle.ply", [-1, 190, 200, 500])
    truncations(f, "clean-box-ascii.ply", [-1, 2, 160, 210])
    add_mutants(f, rng, "ply", [k for k in f if k.startswith("clean-") and "prism" not in k], 45)
    return f


def corpus_vtk(rng):
    f = {}
    b, s, t = box(), icosphere(1), torus()
    f["clean-box-ascii.vtk"] = vtk_legacy(b)
    f["clean-sphere-binary.vtk"] = vtk_legacy(s, binary=True)
    f["clean-torus-ascii-double.vtk"] = vtk_legacy(t, coord="double")
    f["clean-box-5.1-ascii.vtk"] = vtk_legacy(b, version="5.1")
    f["clean-sphere-5.1-binary.vtk"] = vtk_legacy(s, binary=True, version="5.1")
    f["clean-box-crlf.vtk"] = vtk_legacy(b).replace(b"\n", b"\r\n")
    size = sum(len(face) + 1 for face in b[1])
    f["hostile-polygons-size-321.vtk"] = vtk_legacy(b, polygons_size=321)
    f["hostile-polygons-size-short.vtk"] = vtk_legacy(b, polygons_size=size - 5)
    f["hostile-polygons-size-2pow31-1.vtk"] = vtk_legacy(b, polygons_size=2**31 - 1)
    f["hostile-polygons-size-2pow32-1.vtk"] = vtk_legacy(b, polygons_size=2**32 - 1)
    f["hostile-polygons-size-2pow31-1-binary.vtk"] = vtk_legacy(b, True, polygons_size=2**31 - 1)
    f["hostile-polygons-count-1e9.vtk"] = vtk_legacy(b, polygons_count=10**9)
    f["hostile-polygons-count-negative.vtk"] = vtk_legacy(b, polygons_count=-6)
    f["hostile-polygons-size-negative.vtk"] = vtk_legacy(b, polygons_size=-30)
    f["hostile-points-1e9-lowercase.vtk"] = vtk_legacy(b, points_kw="points", points_count=10**9)
    f["hostile-points-1e9-binary-lowercase.vtk"] = vtk_legacy(b, True, points_kw="points",
                                                              points_count=10**9)
    f["hostile-points-1e9.vtk"] = vtk_legacy(b, points_count=10**9)
    f["hostile-points-1e9-tab.vtk"] = vtk_legacy(b, points_kw="POINTS\t", points_count=10**9)
    f["hostile-points-1e9-leading-zeros.vtk"] = vtk_legacy(b, points_count="0" * 32 + "1000000000")
    f["hostile-points-2pow31-1.vtk"] = vtk_legacy(b, points_count=2**31 - 1)
    f["hostile-points-negative.vtk"] = vtk_legacy(b, points_count=-8)
    f["hostile-points-more-than-given.vtk"] = vtk_legacy(b, points_count=9)
    f["hostile-index-out-of-range.vtk"] = vtk_legacy(b).replace(b"\n4 0 ", b"\n4 80 ", 1)
    f["hostile-index-negative.vtk"] = vtk_legacy(b).replace(b"\n4 0 ", b"\n4 -1 ", 1)
    f["hostile-cell-count-1e9.vtk"] = vtk_legacy(b).replace(b"\n4 0 ", b"\n1000000000 0 ", 1)
    f["hostile-coordinate-1..0.vtk"] = vtk_legacy(b).replace(b"\n0.0 ", b"\n1..0 ", 1)
    f["hostile-coordinate-nan.vtk"] = vtk_legacy(b).replace(b"\n0.0 ", b"\nnan ", 1)
    f["hostile-5.1-offsets-decreasing.vtk"] = vtk_legacy(b, version="5.1").replace(
        b"OFFSETS vtktypeint64\n0 4 8", b"OFFSETS vtktypeint64\n0 8 4", 1)
    f["hostile-5.1-offsets-past-end.vtk"] = vtk_legacy(b, version="5.1").replace(
        b" 24\nCONNECTIVITY", b" 2400\nCONNECTIVITY", 1)
    f["hostile-5.1-offsets-negative.vtk"] = vtk_legacy(b, version="5.1").replace(
        b"OFFSETS vtktypeint64\n0 4", b"OFFSETS vtktypeint64\n0 -4", 1)
    f["hostile-5.1-offsets-huge.vtk"] = vtk_legacy(b, version="5.1").replace(
        b"OFFSETS vtktypeint64\n0 4", b"OFFSETS vtktypeint64\n0 4611686018427387904", 1)
    f["hostile-5.1-first-offset-nonzero.vtk"] = vtk_legacy(b, version="5.1").replace(
        b"OFFSETS vtktypeint64\n0 ", b"OFFSETS vtktypeint64\n3 ", 1)
    f["hostile-5.1-count-1.vtk"] = vtk_legacy(b, version="5.1", polygons_count=1)
    f["hostile-5.1-count-0.vtk"] = vtk_legacy(b, version="5.1", polygons_count=0)
    f["hostile-5.1-size-2pow31-1.vtk"] = vtk_legacy(b, version="5.1", polygons_size=2**31 - 1)
    f["hostile-5.1-binary-offsets-huge.vtk"] = vtk_legacy(s, True, version="5.1").replace(
        b"OFFSETS vtktypeint64\n" + struct.pack(">2q", 0, 3),
        b"OFFSETS vtktypeint64\n" + struct.pack(">2q", 0, 2**40), 1)
    f["hostile-unstructured-grid.vtk"] = vtk_legacy(b).replace(b"POLYDATA", b"UNSTRUCTURED_GRID")
    f["hostile-header-only.vtk"] = b"# vtk DataFile Version 4.2\n"
    f["hostile-field-data-huge.vtk"] = vtk_legacy(b) + b"POINT_DATA 8\nFIELD f 1\na 1 1000000000 float\n"
    f["hostile-scalars-huge.vtk"] = vtk_legacy(b) + b"POINT_DATA 1000000000\nSCALARS s float 1\nLOOKUP_TABLE default\n0\n"
    f["hostile-lookup-table-huge.vtk"] = vtk_legacy(b) + b"POINT_DATA 8\nLOOKUP_TABLE t 1000000000\n"
    truncations(f, "clean-box-ascii.vtk", [-1, 30, 90, 200, 400])
    truncations(f, "clean-sphere-binary.vtk", [-1, 100, 300, 600])
    truncations(f, "clean-sphere-5.1-binary.vtk", [-1, 200, 700])
    add_mutants(f, rng, "vtk", [k for k in f if k.startswith("clean-") and "prism" not in k], 45)
    return f


def corpus_vtp(rng):
    f = {}
    b, s, t = box(), icosphere(1), torus()
    f["clean-box-ascii.vtp"] = vtp(b)
    f["clean-sphere-binary.vtp"] = vtp(s, "binary")
    f["clean-sphere-binary-uint64.vtp"] = vtp(s, "binary", header_type="UInt64")
    f["clean-torus-appended.vtp"] = vtp(t, "appended")
    f["clean-torus-binary-zlib.vtp"] = vtp(t, "binary", compress=True)
    f["clean-box-appended-zlib.vtp"] = vtp(b, "appended", compress=True)
    f["hostile-points-invalid-base64.vtp"] = vtp(b, "binary", points_text="!!!not*base64@@@")
    f["hostile-points-base64-padding.vtp"] = vtp(b, "binary", points_text="====")
    f["hostile-points-base64-short.vtp"] = vtp(b, "binary", points_text="AAAA")
    f["hostile-points-ascii-1..0.vtp"] = vtp(b, points_text="1..0 0 0 " + "0 " * 21)
    f["hostile-points-ascii-nan.vtp"] = vtp(b, points_text="nan 0 0 " + "0 " * 21)
    f["hostile-points-ascii-short.vtp"] = vtp(b, points_text="0 0 0")
    f["hostile-number-of-points-1e10.vtp"] = vtp(b, number_of_points="10000000000")
    f["hostile-number-of-points-1e10-single-quotes.vtp"] = vtp(b, number_of_points="'10000000000'")
    f["hostile-number-of-points-1e10-plus.vtp"] = vtp(b, number_of_points="+10000000000")
    f["hostile-number-of-points-1e10-leading-zeros.vtp"] = vtp(
        b, number_of_points="0" * 32 + "10000000000")
    f["hostile-number-of-points-negative.vtp"] = vtp(b, number_of_points="-8")
    f["hostile-number-of-points-9.vtp"] = vtp(b, number_of_points="9")
    f["hostile-number-of-polys-1e10.vtp"] = vtp(b).replace(b'NumberOfPolys="6"',
                                                           b'NumberOfPolys="10000000000"')
    f["hostile-array-header-0xfc0000000-binary.vtp"] = vtp(b, "binary", header_type="UInt64",
                                                           points_header=0xfc0000000)
    f["hostile-array-header-0xfc0000000-appended.vtp"] = vtp(b, "appended", header_type="UInt64",
                                                             points_header=0xfc0000000)
    f["hostile-array-header-2pow32-1-binary.vtp"] = vtp(b, "binary", points_header=2**32 - 1)
    zlib_header = vtp(b, "binary", header_type="UInt64", compress=True)
    f["hostile-zlib-block-size-huge.vtp"] = zlib_header.replace(
        base64.b64encode(struct.pack("<4Q", 1, 96, 96, len(zlib.compress(
            struct.pack("<24f", *[c for p in b[0] for c in p]), 9)))),
        base64.b64encode(struct.pack("<4Q", 1, 0xfc0000000, 0xfc0000000, 40)), 1)
    f["hostile-zlib-blocks-huge.vtp"] = zlib_header.replace(
        base64.b64encode(struct.pack("<4Q", 1, 96, 96, len(zlib.compress(
            struct.pack("<24f", *[c for p in b[0] for c in p]), 9)))),
        base64.b64encode(struct.pack("<4Q", 0xfc0000000, 96, 96, 40)), 1)
    f["hostile-offsets-past-connectivity.vtp"] = vtp(b).replace(b"4 8 12 16 20 24",
                                                                b"4 8 12 16 20 2400")
    f["hostile-offsets-decreasing.vtp"] = vtp(b).replace(b"4 8 12 16 20 24", b"4 8 12 16 24 20")
    f["hostile-offsets-negative.vtp"] = vtp(b).replace(b"4 8 12 16 20 24", b"-4 8 12 16 20 24")
    f["hostile-connectivity-out-of-range.vtp"] = vtp(b).replace(b'format="ascii">0 ',
                                                                b'format="ascii">800 ', 1)
    f["hostile-points-two-components.vtp"] = vtp(b).replace(b'NumberOfComponents="3"',
                                                            b'NumberOfComponents="2"', 1)
    f["hostile-points-zero-components.vtp"] = vtp(b).replace(b'NumberOfComponents="3"',
                                                             b'NumberOfComponents="0"', 1)
    f["hostile-points-type-unknown.vtp"] = vtp(b).replace(b'type="Float32"', b'type="Float128"', 1)
    f["hostile-appended-offset-huge.vtp"] = vtp(b, "appended").replace(b'offset="0"',
                                                                       b'offset="1000000000000"', 1)
    f["hostile-byte-order-big.vtp"] = vtp(s, "binary").replace(b"LittleEndian", b"BigEndian", 1)
    f["hostile-header-type-uint16.vtp"] = vtp(s, "binary").replace(b'"UInt32"', b'"UInt16"', 1)
    f["hostile-unknown-compressor.vtp"] = vtp(t, "binary", compress=True).replace(
        b"vtkZLibDataCompressor", b"vtkLZ4DataCompressor")
    f["hostile-not-xml.vtp"] = b"<VTKFile"
    f["hostile-unclosed.vtp"] = vtp(b)[:-12]
    f["hostile-nested-deep.vtp"] = b'<?xml version="1.0"?>\n' + b"<a>" * 20000 + b"</a>" * 20000
    f["hostile-entity-expansion.vtp"] = (
        b'<?xml version="1.0"?>\n<!DOCTYPE VTKFile [<!ENTITY a "aaaaaaaaaa">'
        b'<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;"><!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">'
        b'<!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;"><!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">'
        b'<!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;"><!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">'
        b']>\n' + vtp(b).split(b"\n", 1)[1].replace(b"<PolyData>", b"<PolyData>&g;", 1))
    f["clean-box-appended-lzma.vtp"] = vtp(b, "appended", compress="lzma")
    # Two pieces (each indexing its own points) make one mesh.
    two = vtp(b)
    piece = two[two.index(b"<Piece"):two.index(b"</Piece>") + len(b"</Piece>\n")]
    f["clean-two-pieces-ascii.vtp"] = two.replace(piece, piece + piece, 1)
    # Pieces whose arrays all point at one appended offset: the work would
    # multiply with the pieces.
    shared = vtp(b, "appended")
    piece = shared[shared.index(b"<Piece"):shared.index(b"</Piece>") + len(b"</Piece>\n")]
    f["hostile-appended-shared-by-300-pieces.vtp"] = shared.replace(piece, piece * 300, 1)
    # Decompression bombs: a million zero points in a few kilobytes.
    zeros = ([(0.0, 0.0, 0.0)] * 1000000, b[1])
    f["hostile-lzma-bomb.vtp"] = vtp(zeros, "appended", compress="lzma")
    f["hostile-zlib-bomb.vtp"] = vtp(zeros, "binary", compress=True)
    f["hostile-image-data-type.vtp"] = vtp(b).replace(b'type="PolyData"', b'type="ImageData"', 1)
    truncations(f, "clean-box-ascii.vtp", [-1, 40, 300, 600])
    truncations(f, "clean-sphere-binary.vtp", [-1, 400, 1000])
    truncations(f, "clean-torus-appended.vtp", [-1, 900, 1500])
    add_mutants(f, rng, "vtp", [k for k in f if k.startswith("clean-") and "prism" not in k], 45)
    return f


FORMATS = {"stl": corpus_stl, "obj": corpus_obj, "off": corpus_off, "ply": corpus_ply,
           "vtk": corpus_vtk, "vtp": corpus_vtp}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(here, "corpus"))
    args = parser.parse_args()
    total_files, total_bytes = 0, 0
    for index, (fmt, make) in enumerate(sorted(FORMATS.items())):
        rng = random.Random(SEED * 100 + index)
        files = make(rng)
        directory = os.path.join(args.out, fmt)
        shutil.rmtree(directory, ignore_errors=True)
        os.makedirs(directory)
        for name, data in sorted(files.items()):
            assert name.endswith("." + fmt), name
            with open(os.path.join(directory, name), "wb") as out:
                out.write(data)
        total_files += len(files)
        total_bytes += sum(len(d) for d in files.values())
        print("%s: %d files, %d bytes" % (fmt, len(files), sum(len(d) for d in files.values())))
    print("total: %d files, %d bytes" % (total_files, total_bytes))


if __name__ == "__main__":
    main()
