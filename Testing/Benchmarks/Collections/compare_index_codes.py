#!/usr/bin/python3
"""Whether two indexes hold the same descriptors, byte for byte.

Reads every entry of each pair of indexes (vtkShapeSimShapeIndex.ReadEntries,
every descriptor decoded, whatever its format version) and compares, per
entry, the box (dimensions, origin, spacing), the ExteriorBin codes and the
field data. Prints one line per pair; exits 1 when any entry differs. Used to
check that index format 4 (tiles) decodes to format 3's codes:

  /usr/bin/python3 Testing/Benchmarks/Collections/compare_index_codes.py OLD.db NEW.db \
      [OLD2.db NEW2.db ...] [--module-path build/lib/python3/dist-packages]
"""
import argparse
import sys


def read(shapesim, path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet, vtkTable

    index = shapesim.vtkShapeSimShapeIndex()
    if not index.Open(path, False):
        sys.exit("%s: cannot open" % path)
    table, blocks = vtkTable(), vtkMultiBlockDataSet()
    if not index.ReadEntries(table, blocks):
        sys.exit("%s: cannot read its entries" % path)
    entries = {}
    for b in range(blocks.GetNumberOfBlocks()):
        name = blocks.GetMetaData(b).Get(vtkMultiBlockDataSet.NAME())
        image = blocks.GetBlock(b)
        fields = image.GetFieldData()
        extra = tuple(
            (fields.GetArrayName(i), tuple(vtk_to_numpy(fields.GetArray(i)).ravel().tolist()))
            for i in range(fields.GetNumberOfArrays()))
        codes = vtk_to_numpy(image.GetPointData().GetArray("ExteriorBin")).tobytes()
        entries[name] = (image.GetDimensions(), image.GetOrigin(), image.GetSpacing(), codes, extra)
    return index.GetFileFormatVersion(), entries


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("indexes", nargs="+")
    parser.add_argument("--module-path", default="build/lib/python3/dist-packages")
    args = parser.parse_args()
    if len(args.indexes) % 2:
        parser.error("indexes come in pairs")
    sys.path.insert(0, args.module_path)
    import shapesim

    differ = 0
    for old, new in zip(args.indexes[0::2], args.indexes[1::2]):
        version_a, a = read(shapesim, old)
        version_b, b = read(shapesim, new)
        same = sum(1 for k in a if k in b and a[k] == b[k])
        codes = sum(len(v[3]) for v in a.values())
        print("%s (format %d) and %s (format %d): %d and %d entries, %d identical (box, codes, "
              "field data), %d codes" % (old, version_a, new, version_b, len(a), len(b), same, codes))
        differ += len(a) + len(b) - 2 * same
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
