#!/usr/bin/python3
"""Writes the seed corpora of fuzz_index and fuzz_labels (Testing/Fuzz/corpus/index/, labels/), seeded.

    /usr/bin/python3 Testing/Fuzz/make_collection_corpus.py --shapesim build/bin/shapesim

Index (corpus/index/):
clean-*:   small valid indexes written by `shapesim index` (resolution 6, 8 bins:
           the query of FuzzShapeIndex.cxx is on that lattice), re-paged to 512-byte
           pages so each file is a few KB; clean-v1-* the same rows as format
           version 1 wrote them (the codes as one LZ4 block; read, and re-coded by
           a writer);
hostile-*: one structured corruption each of a clean index, made with SQL: meta
           outside its range, rows whose sizes, blobs and numbers lie, embeddings
           of the wrong size or range, and schemas that are not ShapeSim's (views,
           triggers, generated columns, missing columns) -- what a hostile or
           damaged index file can hold while still being a valid SQLite file;
           hostile-v2-* lying codes blobs of format version 2 ("SXC1" + one zstd
           frame: wrong tag, frame sizes, concatenated or damaged frames),
           hostile-v1-* of version 1 (LZ4 blocks); clean-lists-three the clean
           index with stored embedding lists (format version 3: two lists in
           meta, made here with SQL as vtkShapeSimEmbeddingLists stores them) and
           hostile-lists-* its lists lying (counts, dimension, sizes, floats,
           list numbers, row ids out of order, in two lists or of no row);
mut-*:     seeded byte mutations of the clean files (SQLite's own page checks).
Labels (corpus/labels/): clean CSVs in the layouts `matrix --labels` reads, hostile ones
(no header, missing columns, quoted commas, NUL bytes, long lines, odd line ends) and
seeded mutations.
Regenerate, never edit by hand.
"""
import argparse
import ctypes
import os
import random
import shutil
import sqlite3
import struct
import subprocess
import sys
import tempfile

import numpy

# The codes' two codings, through the C libraries ShapeSim links (Debian's
# libzstd1 and liblz4-1; no Python bindings needed).
ZSTD = ctypes.CDLL("libzstd.so.1")
LZ4 = ctypes.CDLL("liblz4.so.1")
ZSTD.ZSTD_compressBound.restype = ctypes.c_size_t
ZSTD.ZSTD_compressBound.argtypes = [ctypes.c_size_t]
ZSTD.ZSTD_isError.argtypes = [ctypes.c_size_t]
ZSTD.ZSTD_createCCtx.restype = ctypes.c_void_p
ZSTD.ZSTD_freeCCtx.argtypes = [ctypes.c_void_p]
ZSTD.ZSTD_CCtx_setParameter.restype = ctypes.c_size_t
ZSTD.ZSTD_CCtx_setParameter.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
ZSTD.ZSTD_compress2.restype = ctypes.c_size_t
ZSTD.ZSTD_compress2.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t,
                                ctypes.c_char_p, ctypes.c_size_t]
ZSTD.ZSTD_decompress.restype = ctypes.c_size_t
ZSTD.ZSTD_decompress.argtypes = [ctypes.c_char_p, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_size_t]
LZ4.LZ4_compressBound.argtypes = [ctypes.c_int]
LZ4.LZ4_compress_default.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int]
ZSTD_C_LEVEL, ZSTD_C_CONTENT_SIZE, ZSTD_C_CHECKSUM = 100, 200, 201


def zstd_frame(data, content_size=True, level=9):
    context = ZSTD.ZSTD_createCCtx()
    for parameter, value in ((ZSTD_C_LEVEL, level), (ZSTD_C_CHECKSUM, 1),
                             (ZSTD_C_CONTENT_SIZE, 1 if content_size else 0)):
        assert not ZSTD.ZSTD_isError(ZSTD.ZSTD_CCtx_setParameter(context, parameter, value))
    out = ctypes.create_string_buffer(ZSTD.ZSTD_compressBound(len(data)))
    size = ZSTD.ZSTD_compress2(context, out, len(out), data, len(data))
    ZSTD.ZSTD_freeCCtx(context)
    assert not ZSTD.ZSTD_isError(size)
    return out.raw[:size]


def lz4_block(data):
    out = ctypes.create_string_buffer(LZ4.LZ4_compressBound(len(data)))
    size = LZ4.LZ4_compress_default(data, out, len(data), len(out))
    assert size > 0
    return out.raw[:size]


def planar_residuals(codes, dims):
    """What vtkShapeSimExteriorCodeCoding::Encode compresses: the residuals of
    the planar predictor across y and z, modulo 256."""
    nx, ny, nz = dims
    c = numpy.frombuffer(codes, dtype=numpy.uint8).reshape(nz, ny, nx).astype(numpy.int32)
    p = numpy.zeros((nz + 1, ny + 1, nx), dtype=numpy.int32)
    p[1:, 1:] = c
    r = p[1:, 1:] - p[1:, :-1] - p[:-1, 1:] + p[:-1, :-1]
    return (r % 256).astype(numpy.uint8).tobytes()


def decode_v2(blob, dims):
    """The codes of a version-2 blob ("SXC1" + one zstd frame of residuals)."""
    assert blob[:4] == b"SXC1"
    nx, ny, nz = dims
    out = ctypes.create_string_buffer(nx * ny * nz)
    size = ZSTD.ZSTD_decompress(out, len(out), blob[4:], len(blob) - 4)
    assert size == nx * ny * nz
    r = numpy.frombuffer(out.raw, dtype=numpy.uint8).reshape(nz, ny, nx).astype(numpy.int64)
    codes = (numpy.cumsum(numpy.cumsum(r, axis=1), axis=0) % 256).astype(numpy.uint8).tobytes()
    assert planar_residuals(codes, dims) == out.raw
    return codes


def tiles_of(blob, dims):
    """The directory of a version-4 blob ("SXC2"): the tile size (log2 per axis)
    and per tile (kind, constant value or None, frame start, frame size, the
    offset of its kind byte), tiles in box order (x fastest)."""
    assert blob[:4] == b"SXC2"
    shift = tuple(blob[4:7])
    counts = [(d + (1 << s) - 1) >> s for d, s in zip(dims, shift)]
    at, tiles, frames = 7, [], 0
    for _ in range(counts[0] * counts[1] * counts[2]):
        kind_at, kind = at, blob[at]
        at += 1
        if kind == 0:
            tiles.append((kind, blob[at], None, 0, kind_at))
            at += 1
            continue
        size, bits = 0, 0
        while True:
            b = blob[at]
            at += 1
            size |= (b & 0x7F) << bits
            bits += 7
            if not b & 0x80:
                break
        tiles.append((kind, None, frames, size, kind_at))
        frames += size
    assert at + frames == len(blob)
    return shift, counts, [(k, v, None if f is None else at + f, n, o) for k, v, f, n, o in tiles]


def tile_boxes(dims, shift, counts):
    for z in range(counts[2]):
        for y in range(counts[1]):
            for x in range(counts[0]):
                first = (x << shift[0], y << shift[1], z << shift[2])
                yield tuple(slice(f, min(f + (1 << s), d)) for f, s, d in zip(first, shift, dims))


def tile_residuals(tile):
    """vtkShapeSimExteriorCodeCoding's residuals of one tile (z, y, x array):
    planar across y and z with the tile's faces as zero borders, its first
    row as differences along x."""
    t = tile.astype(numpy.int32)
    nz, ny, nx = t.shape
    p = numpy.zeros((nz + 1, ny + 1, nx), dtype=numpy.int32)
    p[1:, 1:] = t
    r = p[1:, 1:] - p[1:, :-1] - p[:-1, 1:] + p[:-1, :-1]
    r[0, 0, 1:] = t[0, 0, 1:] - t[0, 0, :-1]
    return (r % 256).astype(numpy.uint8).tobytes()


def decode_v4(blob, dims):
    """The codes of a version-4 blob."""
    nx, ny, nz = dims
    shift, counts, tiles = tiles_of(blob, dims)
    codes = numpy.zeros((nz, ny, nx), dtype=numpy.uint8)
    for (kind, value, start, size, _), (sx, sy, sz) in zip(tiles, tile_boxes(dims, shift, counts)):
        if kind == 0:
            codes[sz, sy, sx] = value
            continue
        shape = (sz.stop - sz.start, sy.stop - sy.start, sx.stop - sx.start)
        out = ctypes.create_string_buffer(shape[0] * shape[1] * shape[2])
        assert ZSTD.ZSTD_decompress(out, len(out), blob[start:start + size], size) == len(out)
        r = numpy.frombuffer(out.raw, dtype=numpy.uint8).reshape(shape).astype(numpy.int64)
        r[0, 0] = numpy.cumsum(r[0, 0])
        tile = (numpy.cumsum(numpy.cumsum(r, axis=1), axis=0) % 256).astype(numpy.uint8)
        assert tile_residuals(tile) == out.raw
        codes[sz, sy, sx] = tile
    return codes.tobytes()


def encode_v4(codes, dims, shift=(5, 4, 4)):
    """`codes` as a version-4 blob (the index's own tiles, zstd 12)."""
    nx, ny, nz = dims
    c = numpy.frombuffer(codes, dtype=numpy.uint8).reshape(nz, ny, nx)
    counts = [(d + (1 << s) - 1) >> s for d, s in zip(dims, shift)]
    directory, frames = bytearray(), bytearray()
    for sx, sy, sz in tile_boxes(dims, shift, counts):
        tile = c[sz, sy, sx]
        if (tile == tile.flat[0]).all():
            directory += bytes([0, int(tile.flat[0])])
            continue
        frame = zstd_frame(tile_residuals(tile), level=12)
        directory.append(2 if (tile == 255).any() else 1)
        n = len(frame)
        while True:
            directory.append((n & 0x7F) | (0x80 if n >> 7 else 0))
            n >>= 7
            if not n:
                break
        frames += frame
    return b"SXC2" + bytes(shift) + bytes(directory) + bytes(frames)


def as_version_3(v4, out):
    """The index `v4` as format versions 2 and 3 wrote it: each row's codes one
    zstd frame of planar residuals ("SXC1")."""
    if v4 != out:
        shutil.copyfile(v4, out)
    db = sqlite3.connect(out)
    for i, dims, blob in rows_of(v4 if v4 != out else out):
        db.execute("UPDATE shapes SET codes = ? WHERE id = ?",
                   (b"SXC1" + zstd_frame(planar_residuals(decode_v4(blob, dims), dims)), i))
    db.execute("UPDATE meta SET value = '3' WHERE key = 'version'")
    db.commit()
    db.close()
    repage(out)


def rows_of(path):
    db = sqlite3.connect(path)
    rows = db.execute("SELECT id, nx, ny, nz, codes FROM shapes ORDER BY id").fetchall()
    db.close()
    return [(i, (nx, ny, nz), bytes(codes)) for i, nx, ny, nz, codes in rows]


def as_version_1(v2, out):
    """The index `v2` as format version 1 wrote it: each row's codes one LZ4 block."""
    shutil.copyfile(v2, out)
    db = sqlite3.connect(out)
    for i, dims, blob in rows_of(v2):
        db.execute("UPDATE shapes SET codes = ? WHERE id = ?", (lz4_block(decode_v2(blob, dims)), i))
    db.execute("UPDATE meta SET value = '1' WHERE key = 'version'")
    db.commit()
    db.close()
    repage(out)


def recoded(path, recode):
    """SQL statements setting each row's codes of `path` to recode(codes, dims, blob)."""
    return [("UPDATE shapes SET codes = ? WHERE id = %d" % i, (recode(decode_v2(blob, dims), dims, blob),))
            for i, dims, blob in rows_of(path)]


def flipped(blob, at):
    data = bytearray(blob)
    data[at] ^= 0x5A
    return bytes(data)

HERE = os.path.dirname(os.path.abspath(__file__))


def run(args):
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)


def repage(path):
    db = sqlite3.connect(path)
    db.execute("PRAGMA page_size=512")
    db.execute("VACUUM")
    db.close()


def edited(clean, out, statements):
    shutil.copyfile(clean, out)
    db = sqlite3.connect(out)
    for statement in statements:
        if isinstance(statement, tuple):
            db.execute(statement[0], statement[1])
        else:
            db.executescript(statement)
    db.commit()
    db.close()
    repage(out)


def with_lists(clean, out):
    """`clean` (three rows) with two stored embedding lists, as format version 3
    stores them: centroids = the embeddings of rows 1 and 2, each row in the list
    of its nearest centroid."""
    shutil.copyfile(clean, out)
    db = sqlite3.connect(out)
    rows = db.execute("SELECT id, vector FROM embeddings ORDER BY id").fetchall()
    vectors = {i: numpy.frombuffer(v, dtype="<f4") for i, v in rows}
    centroids = [vectors[rows[0][0]], vectors[rows[1][0]]]
    lists = [[], []]
    for i, v in sorted(vectors.items()):
        distances = [float(((v - c) ** 2).sum()) for c in centroids]
        lists[distances.index(min(distances))].append(i)
    db.execute("UPDATE meta SET value = '3' WHERE key = 'version'")
    db.execute("DELETE FROM meta WHERE key LIKE 'ivf%'")
    db.execute("INSERT INTO meta VALUES('ivf', ?)", ("lists 2 dimension 128 trained %d" % len(rows),))
    db.execute("INSERT INTO meta VALUES('ivf centroids', ?)",
               (numpy.concatenate(centroids).astype("<f4").tobytes(),))
    for n, members in enumerate(lists):
        db.execute("INSERT INTO meta VALUES(?, ?)",
                   ("ivf list %d" % n, struct.pack("<%dq" % len(members), *members)))
    db.commit()
    db.close()
    repage(out)


def doubles(*values):
    return struct.pack("<%dd" % len(values), *values)


def floats(*values):
    return struct.pack("<%df" % len(values), *values)


def write_labels(out):
    rng = random.Random(20261217)
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(out)
    clean = {
        "class": b"file,class\na.stl,femur\nbones/b.ply,tibia\n",
        "two-columns": b"file,class,side\na.stl,femur,left\nbones/b.ply,tibia,right\n",
        "crlf": b"file,side,class\r\na.stl,left,femur\r\n\r\nbones/../bones/b.ply,right,tibia\r\n",
        "spaces": b"file , class \na.stl , femur \n./bones/b.ply,tibia\n",
    }
    hostile = {
        "empty": b"",
        "no-header": b"a.stl,femur\n",
        "no-class-column": b"file,kind\na.stl,femur\n",
        "too-few-columns": b"file,class,side\na.stl,femur\n",
        "only-commas": b"file,class\n,,,,\n,\n",
        "quoted-commas": b'file,class\n"a,b.stl","fe,mur"\n',
        "nul-bytes": b"file,class\na.s\x00tl,fe\x00mur\n",
        "long-line": b"file,class\n" + b"x" * 200000 + b".stl,femur\n",
        "many-columns": b"file," + b",".join(b"c%d" % i for i in range(5000)) + b",class\na.stl,femur\n",
        "absolute-and-dots": b"file,class\n/etc/passwd,x\n../../../../a.stl,y\n" + b"../" * 2000 + b"a,z\n",
        "cr-only": b"file,class\ra.stl,femur\rbones/b.ply,tibia\r",
        "bom": b"\xef\xbb\xbffile,class\na.stl,femur\n",
        "invalid-utf8": b"file,class\n\xff\xfe.stl,\xc3\x28\n",
        "duplicates": b"file,class\na.stl,femur\na.stl,tibia\n./a.stl,patella\n",
    }
    for name, data in sorted(clean.items()):
        open(os.path.join(out, "clean-" + name + ".csv"), "wb").write(data)
    for name, data in sorted(hostile.items()):
        open(os.path.join(out, "hostile-" + name + ".csv"), "wb").write(data)
    seeds = [clean[n] for n in sorted(clean)]
    for i in range(12):
        data = bytearray(seeds[i % len(seeds)])
        for _ in range(rng.choice((1, 2, 4))):
            data[rng.randrange(len(data))] = rng.choice(b",\n\r\x00 ./\"x")
        open(os.path.join(out, "mut-%02d.csv" % i), "wb").write(bytes(data))
    print("%s: %d files" % (out, len(os.listdir(out))))


def write_version_4(clean4, clean3, out, rng):
    """clean-v4-three (format version 4: the codes in tiles), its blobs lying
    (hostile-v4-*: tag, tile sizes, directory, kinds, frame sizes, frames cut,
    lengthened, of another size, damaged, inside codes not as the directory
    says, codes out of range, blobs of the other version's number) and
    byte mutations of it (mut-v4-*)."""
    shutil.copyfile(clean4, os.path.join(out, "clean-v4-three.db"))
    assert rows_of(clean4)[0][2][:4] == b"SXC2"
    # The same codes in tiles of 4^3 voxels (the reader takes any size of 2
    # to 1024 per axis): boxes of resolution 6 then have tiles of every kind.
    clean = os.path.join(out, "clean-v4-small-tiles-three.db")
    edited(clean4, clean, [("UPDATE shapes SET codes = ? WHERE id = %d" % r,
                            (encode_v4(decode_v4(b, d), d, shift=(2, 2, 2)),))
                           for r, d, b in rows_of(clean4)])
    i, dims, blob = rows_of(clean)[1]  # the torus
    shift, counts, tiles = tiles_of(blob, dims)
    coded = next(t for t in tiles if t[0] == 1)
    inside = next(t for t in tiles if t[0] == 2)
    constant = next(t for t in tiles if t[0] == 0)

    def replaced(at, data, length=1):
        return blob[:at] + data + blob[at + length:]

    def leb_length(tile):
        length = 1
        while blob[tile[4] + length] & 0x80:
            length += 1
        return length

    def frame_resized(tile, extra):
        kind, _, start, size, kind_at = tile
        out_ = ctypes.create_string_buffer(1 << 16)
        n = ZSTD.ZSTD_decompress(out_, len(out_), blob[start:start + size], size)
        frame = zstd_frame(out_.raw[:n] + extra, level=12)
        # the size's LEB128 right after the kind byte
        length = 1
        while blob[kind_at + length] & 0x80:
            length += 1
        length += 1
        leb, m = bytearray(), len(frame)
        while True:
            leb.append((m & 0x7F) | (0x80 if m >> 7 else 0))
            m >>= 7
            if not m:
                break
        head = blob[:kind_at + 1] + bytes(leb) + blob[kind_at + length:start]
        shift_by = len(leb) - (length - 1)
        return head + frame + blob[start + size:], shift_by

    out_of_range = bytearray(decode_v4(blob, dims))
    out_of_range[0] = 250
    hostile = {
        "v4-tag-only": b"SXC2",
        "v4-tag-of-v2": b"SXC1" + blob[4:],
        "v4-tile-shift-zero": replaced(4, b"\x00"),
        "v4-tile-shift-eleven": replaced(6, b"\x0b"),
        "v4-directory-cut": blob[:12],
        "v4-kind-unknown": replaced(constant[4], b"\x03"),
        "v4-frame-size-huge": replaced(coded[4] + 1, b"\xff\xff\xff\xff\x0f", leb_length(coded)),
        "v4-frame-size-zero": replaced(coded[4] + 1, b"\x00", leb_length(coded)),
        "v4-frames-cut": blob[:-1],
        "v4-frames-lengthened": blob + b"\x00",
        "v4-frame-of-more-voxels": frame_resized(coded, b"\x00")[0],
        "v4-frame-damaged-inside": flipped(blob, inside[2] + inside[3] // 2),
        "v4-frame-damaged-coded": flipped(blob, coded[2] + coded[3] // 2),
        "v4-frame-damaged-checksum": flipped(blob, coded[2] + coded[3] - 1),
        "v4-inside-said-coded": replaced(inside[4], b"\x01"),
        "v4-coded-said-inside": replaced(coded[4], b"\x02"),
        "v4-constant-said-inside": replaced(constant[4] + 1, b"\xff"),
        "v4-code-out-of-range": encode_v4(bytes(out_of_range), dims),
    }
    for name, data in sorted(hostile.items()):
        edited(clean, os.path.join(out, "hostile-" + name + ".db"),
               [("UPDATE shapes SET codes = ? WHERE id = %d" % i, (data,))])
    # Each version's blobs under the other's number.
    edited(clean, os.path.join(out, "hostile-v4-under-version-3.db"),
           ["UPDATE meta SET value = '3' WHERE key = 'version'"])
    edited(clean3, os.path.join(out, "hostile-v3-under-version-4.db"),
           ["UPDATE meta SET value = '4' WHERE key = 'version'"])
    data0 = open(clean, "rb").read()
    for n in range(8):
        data = bytearray(data0)
        for _ in range(rng.choice((1, 2, 4, 16))):
            position = rng.randrange(len(data))
            data[position] = rng.randrange(256)
        with open(os.path.join(out, "mut-v4-%02d.db" % n), "wb") as f:
            f.write(data)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapesim", required=True, help="the shapesim program")
    parser.add_argument("--out", default=os.path.join(HERE, "corpus"))
    args = parser.parse_args()
    shapesim = os.path.abspath(args.shapesim)
    write_labels(os.path.join(os.path.abspath(args.out), "labels"))
    out = os.path.join(os.path.abspath(args.out), "index")
    rng = random.Random(20261216)

    work = tempfile.mkdtemp()
    try:
        os.chdir(work)
        # Relative paths: the stored paths are then the same on every machine.
        run([shapesim, "generate", "box", "-o", "box.vtp", "--size", "1", "0.6", "0.3", "-q"])
        run([shapesim, "generate", "torus", "-o", "torus.vtp", "--segments", "16", "-q"])
        run([shapesim, "generate", "banana", "-o", "banana.vtp", "--segments", "16", "-q"])
        lattice = ["--resolution", "6", "--bins", "8", "-q"]
        run([shapesim, "index", "box.vtp", "torus.vtp", "banana.vtp", "-o", "three.db"] + lattice)
        run([shapesim, "index", "torus.vtp", "-o", "one.db"] + lattice)
        for name in ("three.db", "one.db"):
            repage(name)
        # Index format version 4 (tiles, "SXC2") as this shapesim writes it;
        # the seeds before it are of format 3 ("SXC1"), as they were made.
        shutil.copyfile("three.db", "three-v4.db")
        for name in ("three.db", "one.db"):
            if rows_of(name)[0][2][:4] == b"SXC2":
                as_version_3(name, name)

        if os.path.isdir(out):
            shutil.rmtree(out)
        os.makedirs(out)
        clean = os.path.join(work, "three.db")
        shutil.copyfile(clean, os.path.join(out, "clean-three.db"))
        shutil.copyfile(os.path.join(work, "one.db"), os.path.join(out, "clean-one.db"))
        # An index written before the embeddings table existed.
        edited(clean, os.path.join(out, "clean-no-embeddings.db"),
               ["DROP TABLE embeddings; DELETE FROM meta WHERE key = 'embedding';"])
        # The same rows as format version 1 wrote them.
        clean_v1 = os.path.join(out, "clean-v1-three.db")
        as_version_1(clean, clean_v1)
        # With stored embedding lists (what an index of ListThreshold entries has).
        clean_lists = os.path.join(out, "clean-lists-three.db")
        with_lists(clean, clean_lists)

        big = 1 << 40
        hostile = {
            # meta
            "meta-resolution-zero": ["UPDATE meta SET value = '0' WHERE key = 'resolution'"],
            "meta-resolution-huge": ["UPDATE meta SET value = '99999999999999999999' WHERE key = 'resolution'"],
            "meta-resolution-text": ["UPDATE meta SET value = '6abc' WHERE key = 'resolution'"],
            "meta-resolution-other": ["UPDATE meta SET value = '7' WHERE key = 'resolution'"],
            "meta-bins-255": ["UPDATE meta SET value = '255' WHERE key = 'bins'"],
            "meta-bins-one": ["UPDATE meta SET value = '1' WHERE key = 'bins'"],
            "meta-version": ["UPDATE meta SET value = '4' WHERE key = 'version'"],
            # version 2's codes under version 1's number, and the reverse
            "meta-version-1-of-v2-codes": ["UPDATE meta SET value = '1' WHERE key = 'version'"],
            "meta-no-format": ["DELETE FROM meta WHERE key = 'format'"],
            "meta-null-values": ["UPDATE meta SET value = NULL"],
            "meta-embedding-other": ["UPDATE meta SET value = 'grid 2x2x2 cell 9' WHERE key = 'embedding'"],
            "meta-missing": ["DROP TABLE meta"],
            # rows
            "rows-none": ["DELETE FROM shapes; DELETE FROM embeddings"],
            "rows-box-zero": ["UPDATE shapes SET nx = 0"],
            "rows-box-negative": ["UPDATE shapes SET ny = -3"],
            "rows-box-huge": ["UPDATE shapes SET nx = %d, ny = %d, nz = %d, codes_size = %d" % (
                1 << 20, 1 << 20, 1 << 20, big)],
            "rows-box-wraps": ["UPDATE shapes SET nx = 4294967302"],
            "rows-size-lies": ["UPDATE shapes SET codes_size = codes_size * 2"],
            "rows-size-negative": ["UPDATE shapes SET codes_size = -1"],
            "rows-codes-truncated": ["UPDATE shapes SET codes = substr(codes, 1, length(codes) / 2)"],
            "rows-codes-empty": [("UPDATE shapes SET codes = ?", (b"",))],
            "rows-codes-null": ["UPDATE shapes SET codes = NULL"],
            "rows-codes-random": [("UPDATE shapes SET codes = ?", (bytes(rng.randrange(256) for _ in range(300)),))],
            "rows-codes-text": ["UPDATE shapes SET codes = 'codes'"],
            "rows-canonical-short": [("UPDATE shapes SET canonical = ?", (doubles(1, 0, 0),))],
            "rows-canonical-nan": [("UPDATE shapes SET canonical = ?", (doubles(*([float("nan")] * 16)),))],
            "rows-canonical-inf": [("UPDATE shapes SET canonical = ?", (doubles(*([float("inf")] + [0.0] * 15)),))],
            "rows-canonical-zero": [("UPDATE shapes SET canonical = ?", (doubles(*([0.0] * 16)),))],
            "rows-moments-nan": [("UPDATE shapes SET moments = ?", (doubles(0.1, float("nan"), 0.2),))],
            "rows-moments-long": [("UPDATE shapes SET moments = ?", (doubles(*([0.1] * 64)),))],
            "rows-volume-zero": ["UPDATE shapes SET volume = 0"],
            "rows-volume-inf": ["UPDATE shapes SET volume = 9e999"],
            "rows-volume-text": ["UPDATE shapes SET volume = 'big'"],
            "rows-occupied-huge": ["UPDATE shapes SET occupied = 9223372036854775807"],
            "rows-occupied-negative": ["UPDATE shapes SET occupied = -1"],
            "rows-path-empty": ["UPDATE shapes SET path = '' WHERE id = 1"],
            "rows-path-long": ["UPDATE shapes SET path = printf('%.*c', 20000, 'p')"],
            "rows-path-nul": [("UPDATE shapes SET path = ?", ("a\x00b",))],
            "rows-id-negative": ["UPDATE shapes SET id = -id; UPDATE embeddings SET id = -id"],
            "rows-hash-blob": [("UPDATE shapes SET hash = ?", (b"\x00\xff",))],
            # embeddings
            "embeddings-short": [("UPDATE embeddings SET vector = ?", (floats(0.5, 0.5),))],
            "embeddings-long": [("UPDATE embeddings SET vector = ?", (floats(*([0.5] * 256)),))],
            "embeddings-nan": [("UPDATE embeddings SET vector = ?", (floats(*([float("nan")] * 128)),))],
            "embeddings-inf": [("UPDATE embeddings SET vector = ?", (floats(*([float("inf")] * 128)),))],
            "embeddings-out-of-range": [("UPDATE embeddings SET vector = ?", (floats(*([7.0] * 128)),))],
            "embeddings-text": ["UPDATE embeddings SET vector = 'vector'"],
            "embeddings-orphans": ["UPDATE embeddings SET id = id + 100"],
            "embeddings-partial": ["DELETE FROM embeddings WHERE id = 2"],
            "embeddings-extra": [("INSERT INTO embeddings VALUES (99, ?)", (floats(*([0.5] * 128)),))],
            # schemas that are not ShapeSim's
            "schema-shapes-missing": ["DROP TABLE shapes"],
            "schema-shapes-no-codes": [
                "CREATE TABLE s2 AS SELECT id, path, key, hash, volume, nx, ny, nz, canonical, moments, "
                "occupied, codes_size FROM shapes; DROP TABLE shapes; ALTER TABLE s2 RENAME TO shapes"],
            "schema-shapes-view-endless": [
                "ALTER TABLE shapes RENAME TO s0; CREATE VIEW shapes AS WITH RECURSIVE c(x) AS "
                "(SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT s0.* FROM s0, c"],
            "schema-meta-view": [
                "ALTER TABLE meta RENAME TO m0; CREATE VIEW meta AS SELECT * FROM m0"],
            "schema-trigger-on-insert": [
                "CREATE TRIGGER t AFTER INSERT ON shapes BEGIN DELETE FROM meta; END"],
            "schema-trigger-endless": [
                "CREATE TRIGGER t BEFORE INSERT ON shapes BEGIN SELECT count(*) FROM (WITH RECURSIVE "
                "c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT x FROM c); END"],
            "schema-generated-codes": [
                "CREATE TABLE s2(id INTEGER PRIMARY KEY, path TEXT NOT NULL, key TEXT NOT NULL UNIQUE, "
                "hash TEXT NOT NULL, volume REAL, nx INTEGER, ny INTEGER, nz INTEGER, canonical BLOB, "
                "moments BLOB, occupied INTEGER, c0 BLOB, codes BLOB AS (zeroblob(400000000)), "
                "codes_size INTEGER); INSERT INTO s2(id, path, key, hash, volume, nx, ny, nz, canonical, "
                "moments, occupied, c0, codes_size) SELECT id, path, key, hash, volume, nx, ny, nz, "
                "canonical, moments, occupied, codes, codes_size FROM shapes; DROP TABLE shapes; "
                "ALTER TABLE s2 RENAME TO shapes"],
            "schema-extra-table": ["CREATE TABLE notes(x); INSERT INTO notes VALUES (1)"],
        }
        # Version-2 blobs ("SXC1" + one zstd frame of planar residuals) that lie.
        hostile.update({
            "v2-codes-untagged": recoded(clean, lambda c, d, b: b[4:]),
            "v2-codes-lz4": recoded(clean, lambda c, d, b: lz4_block(c)),
            "v2-codes-tag-only": [("UPDATE shapes SET codes = ?", (b"SXC1",))],
            "v2-codes-frame-longer": recoded(
                clean, lambda c, d, b: b"SXC1" + zstd_frame(planar_residuals(c, d) + bytes(64))),
            "v2-codes-frame-shorter": recoded(
                clean, lambda c, d, b: b"SXC1" + zstd_frame(planar_residuals(c, d)[:-1])),
            "v2-codes-no-content-size": recoded(
                clean, lambda c, d, b: b"SXC1" + zstd_frame(planar_residuals(c, d), content_size=False)),
            "v2-codes-two-frames": recoded(clean, lambda c, d, b: b + b[4:]),
            "v2-codes-trailing-byte": recoded(clean, lambda c, d, b: b + b"\x00"),
            "v2-codes-cut": recoded(clean, lambda c, d, b: b[:-5]),
            "v2-codes-checksum": recoded(clean, lambda c, d, b: flipped(b, len(b) - 1)),
            "v2-codes-payload": recoded(clean, lambda c, d, b: flipped(b, len(b) // 2 + 4)),
            "v2-codes-header": recoded(clean, lambda c, d, b: flipped(b, 8)),
            # residuals decoding to codes beyond the bins, or the wrong occupancy
            "v2-codes-out-of-range": recoded(
                clean, lambda c, d, b: b"SXC1" + zstd_frame(planar_residuals(bytes([200]) + c[1:], d))),
            "v2-codes-all-inside": recoded(
                clean, lambda c, d, b: b"SXC1" + zstd_frame(planar_residuals(bytes([255]) * len(c), d))),
        })
        for name, statements in sorted(hostile.items()):
            edited(clean, os.path.join(out, "hostile-" + name + ".db"), statements)
        # Version-1 blobs that lie, for the read and the writer's re-coding.
        hostile_v1 = {
            "v1-codes-random": [("UPDATE shapes SET codes = ?", (bytes(rng.randrange(256) for _ in range(300)),))],
            "v1-codes-truncated": ["UPDATE shapes SET codes = substr(codes, 1, length(codes) / 2)"],
            "v1-size-lies": ["UPDATE shapes SET nx = nx * 512, codes_size = codes_size * 512"],
            "v1-codes-out-of-range": recoded(clean, lambda c, d, b: lz4_block(bytes([200]) + c[1:])),
            "v1-one-row-bad": [("UPDATE shapes SET codes = ? WHERE id = 3", (b"\x00" * 40,))],
        }
        for name, statements in sorted(hostile_v1.items()):
            edited(clean_v1, os.path.join(out, "hostile-" + name + ".db"), statements)
        # Embedding lists that lie (vtkShapeSimEmbeddingLists: readers check
        # every count, size, list number and float before using them).
        ids = lambda *values: struct.pack("<%dq" % len(values), *values)
        hostile_lists = {
            "lists-spec-garbage": ["UPDATE meta SET value = 'lists x' WHERE key = 'ivf'"],
            "lists-spec-blob": [("UPDATE meta SET value = ? WHERE key = 'ivf'", (b"lists 2",))],
            "lists-count-huge": ["UPDATE meta SET value = 'lists 99999999999 dimension 128 trained 3'"
                                 " WHERE key = 'ivf'"],
            "lists-count-maximum": ["UPDATE meta SET value = 'lists 65536 dimension 128 trained 3'"
                                    " WHERE key = 'ivf'"],
            "lists-count-zero": ["UPDATE meta SET value = 'lists 0 dimension 128 trained 3' WHERE key = 'ivf'"],
            "lists-count-one": ["UPDATE meta SET value = 'lists 1 dimension 128 trained 3' WHERE key = 'ivf'"],
            "lists-dimension": ["UPDATE meta SET value = 'lists 2 dimension 64 trained 3' WHERE key = 'ivf'"],
            "lists-trained-zero": ["UPDATE meta SET value = 'lists 2 dimension 128 trained 0' WHERE key = 'ivf'"],
            "lists-centroids-short": [("UPDATE meta SET value = ? WHERE key = 'ivf centroids'", (floats(0.5),))],
            "lists-centroids-long": [("UPDATE meta SET value = ? WHERE key = 'ivf centroids'",
                                      (floats(*([0.5] * 384)),))],
            "lists-centroids-nan": [("UPDATE meta SET value = ? WHERE key = 'ivf centroids'",
                                     (floats(*([float("nan")] * 256)),))],
            "lists-centroids-inf": [("UPDATE meta SET value = ? WHERE key = 'ivf centroids'",
                                     (floats(*([float("inf")] + [0.5] * 255)),))],
            "lists-centroids-text": ["UPDATE meta SET value = 'c' WHERE key = 'ivf centroids'"],
            "lists-centroids-missing": ["DELETE FROM meta WHERE key = 'ivf centroids'"],
            "lists-list-missing": ["DELETE FROM meta WHERE key = 'ivf list 1'"],
            "lists-list-extra": [("INSERT INTO meta VALUES('ivf list 2', ?)", (ids(1),))],
            "lists-list-renamed": ["UPDATE meta SET key = 'ivf list 7' WHERE key = 'ivf list 1'"],
            "lists-list-text": ["UPDATE meta SET value = 'ids' WHERE key = 'ivf list 0'"],
            "lists-list-odd-size": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (ids(1, 2) + b"\x00",))],
            "lists-list-huge": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (bytes(1 << 20),))],
            "lists-list-unsorted": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (ids(3, 1),)),
                                    ("UPDATE meta SET value = ? WHERE key = 'ivf list 1'", (ids(2),))],
            "lists-list-duplicate": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (ids(1, 2),)),
                                     ("UPDATE meta SET value = ? WHERE key = 'ivf list 1'", (ids(2),))],
            "lists-list-no-row": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (ids(1, 99),)),
                                  ("UPDATE meta SET value = ? WHERE key = 'ivf list 1'", (ids(2),))],
            "lists-list-negative": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (ids(-5, 1),)),
                                    ("UPDATE meta SET value = ? WHERE key = 'ivf list 1'", (ids(2),))],
            "lists-list-max-id": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'",
                                   (ids(1, (1 << 63) - 1),)),
                                  ("UPDATE meta SET value = ? WHERE key = 'ivf list 1'", (ids(2),))],
            "lists-short-by-one": [("UPDATE meta SET value = ? WHERE key = 'ivf list 0'", (ids(1),)),
                                   ("UPDATE meta SET value = ? WHERE key = 'ivf list 1'", (ids(2),))],
            "lists-under-version-2": ["UPDATE meta SET value = '2' WHERE key = 'version'"],
        }
        for name, statements in sorted(hostile_lists.items()):
            edited(clean_lists, os.path.join(out, "hostile-" + name + ".db"), statements)

        seeds = [os.path.join(out, n) for n in sorted(os.listdir(out)) if n.startswith("clean-")]
        for i in range(24):
            data = bytearray(open(seeds[i % len(seeds)], "rb").read())
            for _ in range(rng.choice((1, 2, 4, 16))):
                position = rng.randrange(len(data))
                data[position] = rng.randrange(256)
            with open(os.path.join(out, "mut-%02d.db" % i), "wb") as f:
                f.write(data)
        write_version_4(os.path.join(work, "three-v4.db"), os.path.join(work, "three.db"), out, rng)
    finally:
        shutil.rmtree(work)
    total = sum(os.path.getsize(os.path.join(out, n)) for n in os.listdir(out))
    print("%s: %d files, %d bytes" % (out, len(os.listdir(out)), total))


if __name__ == "__main__":
    sys.exit(main())
