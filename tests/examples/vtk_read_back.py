#!/usr/bin/python3
"""The VTK series of io/vtk_series.hpp read back by VTK itself (Debian's python3-vtk9): every file
the .pvd lists is read with vtkXMLPolyDataReader and checked against expected.json, which the
writer test (tests/unit/test_vtk_series.cpp, case "the series the Python check reads") derives
from its scene: points and cells of each kind, the arrays and their components and tuples, the
FieldData TimeValue against the .pvd timestep, the surface names; and, from the data, frame 0's
displacement is 0 and a later frame's is its points minus frame 0's, the broken_bonds add up to
two per crack, every value is finite. Prints each check; exits 1 at the first mismatch.
Usage: vtk_read_back.py SERIES_DIR"""
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    import vtk
except ImportError as error:  # the CTest needs it: name the package
    sys.exit(f"vtk_read_back: cannot import vtk ({error}); install the Debian package python3-vtk9")

folder = sys.argv[1]
expected = json.load(open(os.path.join(folder, "expected.json")))
KINDS = ["particles", "contacts", "cracks", "surfaces"]
checks = 0


def fail(message):
    print(f"vtk_read_back: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def check(ok, message):
    global checks
    if not ok:
        fail(message)
    checks += 1


def read(path):
    """The file through vtkXMLPolyDataReader; any error or warning it raises is a failure."""
    reader = vtk.vtkXMLPolyDataReader()
    messages = []
    for event in ("ErrorEvent", "WarningEvent"):
        reader.AddObserver(event, lambda obj, ev, m=messages: m.append(ev))
    output = vtk.vtkFileOutputWindow()
    output.SetFileName(os.devnull)
    vtk.vtkOutputWindow.SetInstance(output)
    check(reader.CanReadFile(path), f"{path}: vtkXMLPolyDataReader cannot read it")
    reader.SetFileName(path)
    reader.Update()
    check(not messages and reader.GetErrorCode() == 0, f"{path}: the reader reported {messages or reader.GetErrorCode()}")
    return reader.GetOutput()


def tuples(array):
    n, c = array.GetNumberOfTuples(), array.GetNumberOfComponents()
    return [tuple(array.GetComponent(i, k) for k in range(c)) for i in range(n)]


tree = ET.parse(os.path.join(folder, expected["pvd"]))
root = tree.getroot()
check(root.get("type") == "Collection", "the .pvd is not a VTK Collection")
datasets = root.findall("./Collection/DataSet")
times = []
for d in datasets:
    t = float(d.get("timestep"))
    if not times or times[-1] != t:
        times.append(t)
frames = expected["frames"]
check(len(times) == len(frames), f"the .pvd lists {len(times)} timesteps, expected {len(frames)}")
check(all(a < b for a, b in zip(times, times[1:])), f"the .pvd timesteps do not increase: {times}")
for t, frame in zip(times, frames):
    check(t == frame["time"], f"the .pvd timestep {t!r} is not the frame time {frame['time']!r}")
print(f"vtk_read_back: {expected['pvd']} lists {len(datasets)} files in {len(times)} frames at t = {times} s")

reference = None  # frame 0's particle points
for d in datasets:
    t, part, name = float(d.get("timestep")), int(d.get("part")), d.get("file")
    frame = frames[times.index(t)]
    kind = KINDS[part]
    check(kind in frame, f"{name}: part {part} ({kind}) is not expected at t = {t}")
    want = frame[kind]
    path = os.path.join(folder, name)
    check(os.path.isfile(path), f"{name}: listed in the .pvd but missing")
    check(name.startswith(os.path.splitext(expected["pvd"])[0] + "_" + kind + "_"), f"{name}: not named for part {kind}")
    data = read(path)
    got = {"points": data.GetNumberOfPoints(), "verts": data.GetNumberOfVerts(), "lines": data.GetNumberOfLines(),
           "polys": data.GetNumberOfPolys()}
    for key, value in got.items():
        check(value == want[key], f"{name}: {value} {key}, expected {want[key]}")
    cells = want["verts"] + want["lines"] + want["polys"]
    check(data.GetNumberOfCells() == cells, f"{name}: {data.GetNumberOfCells()} cells, expected {cells}")
    time_value = data.GetFieldData().GetArray("TimeValue")
    check(time_value is not None and time_value.GetValue(0) == t, f"{name}: FieldData TimeValue is not {t}")

    for where, attributes, n in (("point", data.GetPointData(), got["points"]), ("cell", data.GetCellData(), cells)):
        wanted = expected[where + "_arrays"].get(kind, {})
        names = [attributes.GetArrayName(k) for k in range(attributes.GetNumberOfArrays())]
        check(sorted(names) == sorted(wanted), f"{name}: {where} arrays {names}, expected {sorted(wanted)}")
        for array_name, components in wanted.items():
            a = attributes.GetArray(array_name)
            check(a.GetNumberOfComponents() == components,
                  f"{name}: {array_name} has {a.GetNumberOfComponents()} components, expected {components}")
            check(a.GetNumberOfTuples() == n, f"{name}: {array_name} has {a.GetNumberOfTuples()} tuples, expected {n}")
            check(all(math.isfinite(v) for row in tuples(a) for v in row), f"{name}: {array_name} is not finite")
    points = [data.GetPoint(i) for i in range(got["points"])]
    check(all(math.isfinite(v) for p in points for v in p), f"{name}: a point is not finite")

    if kind == "particles":
        displacement = tuples(data.GetPointData().GetArray("displacement"))
        if reference is None:
            reference = points
            check(all(v == 0.0 for row in displacement for v in row), f"{name}: frame 0's displacement is not 0")
        else:
            # Exact: the writer's text round-trips, and the difference is the one it computed.
            for i, (p, p0, u) in enumerate(zip(points, reference, displacement)):
                check(all(p[k] - p0[k] == u[k] for k in range(3)),
                      f"{name}: particle {i}'s displacement {u} is not its motion since frame 0")
        broken = sum(v[0] for v in tuples(data.GetPointData().GetArray("broken_bonds")))
        check(broken == want["broken_bonds_sum"], f"{name}: broken_bonds add up to {broken}, expected {want['broken_bonds_sum']}")
    if kind == "surfaces":
        names = data.GetFieldData().GetAbstractArray("name")
        got_names = [names.GetValue(k) for k in range(names.GetNumberOfValues())] if names else []
        check(got_names == want["names"], f"{name}: surface names {got_names}, expected {want['names']}")
    print(f"vtk_read_back: {name}: {got['points']} points, {cells} cells, arrays as expected")

check(reference is not None, "no particle file was listed")
print(f"vtk_read_back: OK, {checks} checks")
