"""Tests of `import fabkit` (python/): a mesh round trip through numpy, each pipeline on a small model
compared field by field with the CLI's report.json, the error path, the GIL and progress.

Run by ctest (tests/CMakeLists.txt) with PYTHONPATH at the built module and FABKIT_BINARY,
FABKIT_DATA_DIR and FABKIT_SOURCE_DIR set; uses Debian's python3-numpy and python3-pytest."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import fabkit

BINARY = os.environ["FABKIT_BINARY"]
DATA = os.environ["FABKIT_DATA_DIR"]
SOURCE = os.environ["FABKIT_SOURCE_DIR"]
SPHERE = os.path.join(DATA, "sphere.off")
CROSS = os.path.join(SOURCE, "examples", "patterns", "cross.json")

# What two runs never repeat (timings, memory, the commit, the command line) is left out of the
# comparisons, as scripts/compare_outputs.py does for whole output trees.
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
from compare_outputs import strip  # noqa: E402


def cli(*args):
    """Runs the fabkit CLI; returns (exit code, stdout, stderr)."""
    done = subprocess.run([BINARY, *args], capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr


def cli_report(tmp_path, *args):
    out = str(tmp_path / "cli")
    code, _, err = cli(*args, "-q", "-o", out)
    assert code == 0, err
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f), out


def cli_error(*args):
    """The one-line message the CLI prints for a refused input, without its "fabkit: ...: " prefix."""
    code, _, err = cli(*args, "-q")
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return code, lines[0].split(": ", 2)[2]


def parse_off(path):
    """An OFF reader written here (not fabkit's): positions and triangles."""
    with open(path) as f:
        words = [w for line in f for w in line.split("#")[0].split()]
    assert words[0] == "OFF"
    nv, nf = int(words[1]), int(words[2])
    values = words[4:]
    vertices = np.array([float(x) for x in values[: 3 * nv]]).reshape(nv, 3)
    faces, pos = [], 3 * nv
    for _ in range(nf):
        k = int(values[pos])
        assert k == 3
        faces.append([int(x) for x in values[pos + 1 : pos + 4]])
        pos += 1 + k
    return vertices, np.array(faces)


def test_a_mesh_goes_through_numpy_and_back(tmp_path):
    mesh = fabkit.read_mesh(SPHERE)
    vertices, faces = parse_off(SPHERE)
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.shape == vertices.shape
    assert mesh.faces.dtype == np.int32 and mesh.faces.shape == faces.shape
    np.testing.assert_array_equal(mesh.vertices, vertices)
    np.testing.assert_array_equal(mesh.faces, faces)
    # The arrays are copies: editing them leaves the mesh as it was.
    v = mesh.vertices
    v[0] = 1e9
    assert mesh.vertices[0, 0] == vertices[0, 0]
    # Changed in numpy, written by fabkit, read back here: exactly what was given.
    changed = fabkit.Mesh(vertices * 2.5 + 1.0, faces[:, ::-1])
    fabkit.write_mesh(changed, str(tmp_path / "changed.off"))
    v2, f2 = parse_off(str(tmp_path / "changed.off"))
    np.testing.assert_array_equal(v2, vertices * 2.5 + 1.0)
    np.testing.assert_array_equal(f2, faces[:, ::-1])
    # A (vertices, faces) pair works wherever a Mesh does.
    assert fabkit.info((vertices, faces))["faces"] == len(faces)
    with pytest.raises(ValueError):
        fabkit.Mesh(vertices[:, :2], faces)
    with pytest.raises(ValueError):
        fabkit.Mesh(vertices, faces + len(vertices))
    with pytest.raises(ValueError):  # would wrap to a valid index as 32-bit
        fabkit.Mesh(vertices, faces.astype(np.int64) + (1 << 32))
    with pytest.raises(ValueError):
        fabkit.Mesh(vertices, faces.astype(np.float64))


def test_info_is_what_the_cli_reports():
    code, out, err = cli("info", "--json", SPHERE)
    assert code == 0, err
    expected = json.loads(out)
    del expected["report"]
    assert fabkit.info(fabkit.read_mesh(SPHERE)) == expected


def test_repair_is_what_the_cli_does(tmp_path):
    path = os.path.join(DATA, "hedra_open.off")  # one hole to fill
    report, out = cli_report(tmp_path, "repair", path)
    repaired, summary = fabkit.repair(fabkit.read_mesh(path))
    assert strip(summary) == strip(report["results"])
    vertices, faces = parse_off(os.path.join(out, "repaired.off"))
    np.testing.assert_array_equal(repaired.vertices, vertices)
    np.testing.assert_array_equal(repaired.faces, faces)
    assert summary["after"]["watertight"] is True and summary["holes_filled"] == 1


def test_joinery_is_what_the_cli_makes(tmp_path):
    report, out = cli_report(tmp_path, "joinery", SPHERE)
    result = fabkit.joinery(fabkit.read_mesh(SPHERE), input_name=SPHERE)
    assert strip(result.results) == strip(report["results"])
    assert result.stats["pieces"] == report["results"]["stats"]["pieces"] > 1
    with open(os.path.join(out, "assembly.json")) as f:
        assert result.assembly == json.load(f)
    assert len(result.parts) == result.stats["pieces"]
    assert all(ring.shape[1] == 2 for part in result.parts for ring in part["cut"])
    # The files written from Python are the CLI's, byte for byte (report.json aside).
    result.write(str(tmp_path / "py"))
    for name in ["assembly.json", "assembly.html", "structure.glb", "sheets/sheet-01.svg", "sheets/sheet-01.dxf"]:
        with open(os.path.join(out, name), "rb") as a, open(str(tmp_path / "py" / name), "rb") as b:
            assert a.read() == b.read(), name


def test_flexmold_is_what_the_cli_makes(tmp_path):
    options = ["--resolution", "20", "--patch-count", "4"]
    report, out = cli_report(tmp_path, "flexmold", SPHERE, *options)
    result = fabkit.flexmold(fabkit.read_mesh(SPHERE), resolution=20, patch_count=4, input_name=SPHERE)
    assert strip(result.results) == strip(report["results"])
    assert result.stats["final_pieces"] == report["results"]["stats"]["final_pieces"]
    mold = result.mold
    assert mold.faces.shape[1] == 3 and mold.vertices.shape[1] == 3
    assert fabkit.info(mold)["watertight"] is True
    assert len(result.cut_lines) >= 1 and all(line.shape[1] == 3 for line in result.cut_lines)
    result.write(str(tmp_path / "py"))
    for name in ["mold.stl", "mold.3mf", "cuts.obj", "preview.glb"]:
        with open(os.path.join(out, name), "rb") as a, open(str(tmp_path / "py" / name), "rb") as b:
            assert a.read() == b.read(), name


def test_texture_is_what_the_cli_computes(tmp_path):
    report, _ = cli_report(tmp_path, "texture", "tile", CROSS, "--cells", "2x2x1", "--resolution", "12")
    tile = fabkit.texture.tile(CROSS, cells=(2, 2, 1), resolution=12)
    assert strip(tile.stats) == strip(report["results"]["stats"])
    assert tile.block.faces.shape[0] == report["results"]["stats"]["surface"]["faces"]
    nodes, tets = tile.cell_tets
    assert tets.shape[1] == 4 and nodes.shape[1] == 3
    (tmp_path / "h").mkdir()
    report, _ = cli_report(tmp_path / "h", "texture", "homogenize", CROSS, "--resolution", "12")
    h = fabkit.texture.homogenize(CROSS, resolution=12)
    assert strip(h.stats) == strip(report["results"]["stats"])
    np.testing.assert_array_equal(h.C, np.array(report["results"]["stats"]["C"]))
    np.testing.assert_allclose(h.S @ h.C, np.eye(6), atol=1e-9)
    (tmp_path / "e").mkdir()
    report, out = cli_report(tmp_path / "e", "texture", "enumerate")
    e = fabkit.texture.enumerate()
    assert strip(e.stats) == strip(report["results"]["stats"])
    assert len(e.topologies) == e.stats["topologies"] == 1205
    with open(os.path.join(out, "topologies.json")) as f:
        assert len(json.load(f)["topologies"]) == 1205


def test_fit_and_lookup_are_what_the_cli_computes(tmp_path):
    # Out of reach in 3 iterations (the cross has ν ≈ 0): the CLI exits 3 after writing the closest
    # point, the binding returns it with stats["reached"] false.
    out = str(tmp_path / "cli")
    code, _, err = cli("texture", "fit", CROSS, "--E", "2MPa", "--nu", "0.2", "--resolution", "12",
                       "--max-iterations", "3", "-q", "-o", out)
    assert code == 3, err
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    fit = fabkit.texture.fit(CROSS, E=2.0, nu=0.2, resolution=12, max_iterations=3)
    assert not fit.stats["reached"]
    cli_stats = report["results"]["stats"]
    assert strip(fit.stats) == strip({k: cli_stats[k] for k in fit.stats})
    np.testing.assert_array_equal(fit.C, np.array(cli_stats["C"]))
    with open(os.path.join(out, "pattern.json")) as f:
        assert fit.pattern == json.load(f)
    with pytest.raises(TypeError):
        fabkit.texture.fit(CROSS, E=2.0, nu=0.2, resolutoin=12)
    with pytest.raises(fabkit.InputError):
        fabkit.texture.fit(CROSS, E=2.0)
    # The shipped library: the nearest entry, as `texture lookup --no-fit` returns it.
    library = fabkit.texture.read_library()
    entry = library.entries[len(library.entries) // 2]
    (tmp_path / "l").mkdir()
    report, out = cli_report(tmp_path / "l", "texture", "lookup", "--E", f"{entry['E']!r}MPa", "--nu",
                             repr(entry["nu"]), "--no-fit")
    look = fabkit.texture.lookup(entry["E"], entry["nu"], fit=False)
    assert strip(look.stats) == strip(report["results"]["stats"])
    assert look.pattern == entry["pattern"]
    with open(os.path.join(out, "pattern.json")) as f:
        assert look.pattern == json.load(f)
    with pytest.raises(fabkit.InfeasibleError):
        fabkit.texture.lookup(0.01, 0.3)  # far below the softest entry


def test_errors_raise_with_the_cli_message(tmp_path):
    garbage = tmp_path / "garbage.off"
    garbage.write_text("not a mesh\n")
    code, message = cli_error("info", str(garbage))
    assert code == 2
    with pytest.raises(fabkit.InputError) as e:
        fabkit.read_mesh(str(garbage))
    assert str(e.value) == message
    assert issubclass(fabkit.InputError, ValueError)

    code, message = cli_error("joinery", SPHERE, "--kerf", "5mm", "-o", str(tmp_path / "j"))
    assert code == 2
    with pytest.raises(fabkit.InputError) as e:
        fabkit.joinery(fabkit.read_mesh(SPHERE), kerf_mm=5.0)
    assert str(e.value) == message

    options = ["--resolution", "20", "--patch-count", "4", "--max-stretch", "1.0001"]
    code, message = cli_error("flexmold", SPHERE, *options, "-o", str(tmp_path / "f"))
    assert code == 3
    with pytest.raises(fabkit.InfeasibleError) as e:
        fabkit.flexmold(fabkit.read_mesh(SPHERE), resolution=20, patch_count=4, max_stretch=1.0001, input_name=SPHERE)
    assert str(e.value) == message

    with pytest.raises(TypeError, match="unexpected keyword argument 'thickness'"):
        fabkit.joinery(fabkit.read_mesh(SPHERE), thickness=3.0)
    with pytest.raises(TypeError, match="thickness_mm has the wrong type"):
        fabkit.joinery(fabkit.read_mesh(SPHERE), thickness_mm="thick")


def test_the_gil_is_free_while_a_pipeline_runs():
    mesh = fabkit.read_mesh(SPHERE)
    done = []
    worker = threading.Thread(target=lambda: done.append(fabkit.flexmold(mesh, resolution=20, patch_count=4)))
    ticks = 0
    start = time.monotonic()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    seconds = time.monotonic() - start
    assert len(done) == 1
    # Holding the GIL for the whole run would let this thread tick about once.
    assert seconds > 0.5 and ticks > 0.2 * seconds / 0.001, (ticks, seconds)


def test_ctrl_c_and_a_raising_progress_end_the_run_with_their_exception():
    mesh = fabkit.read_mesh(SPHERE)
    # Ctrl-C in the middle of a run (the main thread's signal, as from a terminal).
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        fabkit.flexmold(mesh, resolution=20, patch_count=4)
    timer.join()
    assert time.monotonic() - start < 60

    # A progress function that raises, on an update and on a stage's end (a C++ destructor).
    def fail_on(kind):
        def progress(k, stage, fraction, text):
            if k == kind:
                raise ZeroDivisionError(f"{kind} of {stage}")
        return progress

    for kind in ("update", "end"):
        with pytest.raises(ZeroDivisionError):
            fabkit.texture.tile(CROSS, cells=(1, 1, 1), resolution=12, progress=fail_on(kind))
    # The module still works afterwards.
    assert fabkit.info(mesh)["faces"] == mesh.num_faces


def test_progress_reports_every_stage_in_order():
    events = []
    fabkit.texture.tile(CROSS, cells=(1, 1, 1), resolution=12, progress=lambda *e: events.append(e))
    begun = [stage for kind, stage, _, _ in events if kind == "begin"]
    ended = [stage for kind, stage, _, _ in events if kind == "end"]
    assert begun == ended == ["mesh", "tile"]
    assert all(0.0 <= fraction <= 1.0 for _, _, fraction, _ in events)
    with pytest.raises(TypeError):
        fabkit.texture.tile(CROSS, progress=42)
