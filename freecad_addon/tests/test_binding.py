"""The ctypes binding against the built library: reports, parameters, errors, cancel."""

import json
import math
import os
import re
import threading
import time

import pytest

from shape_terra import binding

import truth as truthio  # scripts/fixtures/truth.py: plain-python fixture readers


def cube(n=4, size=10.0):
    """A closed cube surface of side `size`, each face an n x n grid of quads split in two."""
    pts, index, tris = [], {}, []

    def vid(p):
        k = tuple(round(c, 9) for c in p)
        if k not in index:
            index[k] = len(pts)
            pts.append(k)
        return index[k]

    for axis in range(3):
        for side in (0.0, size):
            u, v = [a for a in range(3) if a != axis]
            grid = {}
            for i in range(n + 1):
                for j in range(n + 1):
                    p = [0.0] * 3
                    p[axis], p[u], p[v] = side, size * i / n, size * j / n
                    grid[i, j] = vid(p)
            flip = (side > 0) == (axis == 1)  # outward orientation
            for i in range(n):
                for j in range(n):
                    a, b, c, d = grid[i, j], grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1]
                    for t in ((a, b, c), (a, c, d)):
                        tris.append(t[::-1] if flip else t)
    return [c for p in pts for c in p], [i for t in tris for i in t]


def test_version_is_the_crate_version(lib):
    cargo = open(os.path.join(os.path.dirname(__file__), "..", "..", "Cargo.toml")).read()
    want = re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)
    assert want in lib.version()


def test_a_mesh_from_arrays_gives_a_report_v1(lib):
    xyz, tris = cube()
    report = lib.recognize_arrays(xyz, tris)
    assert report["schema"] == "shape-terra/report/v1"
    assert report["input"]["vertices"] == len(xyz) // 3
    assert report["input"]["faces"] == len(tris) // 3
    covered = set(report["leftover"])
    for f in report["features"]:
        assert f["kind"] in ("protrusion", "pocket")
        assert abs(math.hypot(*f["direction"]) - 1.0) < 1e-6
        covered |= set(f["vertices"])
    assert covered == set(range(len(xyz) // 3)), "every vertex is in a feature or leftover"


def test_defaults_shown_to_users_are_the_librarys(lib):
    xyz, tris = cube()
    params = lib.recognize_arrays(xyz, tris)["params"]
    d = lib.defaults()
    # The report's params, less the region's size, are exactly the defaults the binding reads.
    assert {k: v for k, v in params.items() if k != "region_vertices"} == d
    for name in ("eigenpairs", "eigen_tol", "t_min", "t_max", "t_step", "mu", "similarity",
                 "similarity_levels", "refine", "edge_length", "intrinsic_delaunay", "seed",
                 "method", "skip_heat"):
        assert name in d, name


def test_every_library_parameter_can_be_set_from_python(lib):
    """Each parameter the library lists goes through Params to the library and comes back in
    the report: a parameter the binding could not pass fails here."""
    xyz, tris = cube()
    d = lib.defaults()
    changed = {}
    for name, v in d.items():
        if isinstance(v, bool):
            changed[name] = not v if name != "skip_heat" else v
        elif isinstance(v, int):
            changed[name] = v + 1
        elif isinstance(v, float):
            changed[name] = v * 0.5 if name not in ("eigen_shift",) else v * 2.0
        else:
            changed[name] = v
    # Values that must stay in range or would make the test slow.
    changed.update(eigenpairs=20, similarity=0.8, method="rims", refine="never", threads=1)
    got = lib.recognize_arrays(xyz, tris, binding.Params(**changed))["params"]
    for name, v in changed.items():
        assert got[name] == v, (name, got[name], v)


def test_parameters_reach_the_library(lib):
    xyz, tris = cube()
    region = sorted(set(tris[:6]))  # the corners of the first two triangles
    p = binding.Params(eigenpairs=40, eigen_tol=1e-7, t_min=0.002, t_max=0.5, t_step=0.004, mu=3.0, similarity=0.9,
                       edge_length=1.5, refine="never", seed=7, region=region)
    got = lib.recognize_arrays(xyz, tris, p)["params"]
    assert got["eigenpairs"] == 40 and got["eigen_tol"] == 1e-7
    assert (got["t_min"], got["t_max"], got["t_step"]) == (0.002, 0.5, 0.004)
    assert got["mu"] == 3.0 and got["similarity"] == 0.9 and got["edge_length"] == 1.5
    assert got["refine"] == "never" and got["seed"] == 7
    assert got["region_vertices"] == len(region)


def test_a_fixture_file_reads_with_the_fixture_numbering(lib, fixtures_dir):
    path = os.path.join(fixtures_dir, "block_top", "boss_circle.raw.ply")
    pts, tris = truthio.read_mesh(path)
    report = lib.recognize_file(path)
    assert report["input"]["vertices"] == len(pts)
    assert report["input"]["faces"] == len(tris)
    assert report["input"]["path"].endswith("boss_circle.raw.ply")
    # the same mesh passed as arrays gives the same report apart from the path and timings
    same = lib.recognize_arrays([c for p in pts for c in p], [i for t in tris for i in t])
    for k in ("features", "leftover", "params"):
        assert same[k] == report[k], k


# -- errors -----------------------------------------------------------------------------


def test_a_missing_file_is_an_io_error_naming_it(lib, tmp_path):
    path = str(tmp_path / "no_such_part.ply")
    with pytest.raises(binding.ShapeTerraError) as e:
        lib.mesh_read(path)
    assert e.value.status_name == "ST_ERR_IO"
    assert "no_such_part.ply" in e.value.message


def test_a_garbage_file_is_a_parse_error(lib, tmp_path):
    path = tmp_path / "junk.ply"
    path.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n")
    with pytest.raises(binding.ShapeTerraError) as e:
        lib.mesh_read(str(path))
    assert e.value.status_name in ("ST_ERR_PARSE", "ST_ERR_INVALID_MESH")
    assert "junk.ply" in e.value.message


def test_bad_arrays_are_invalid_mesh_errors(lib):
    xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    with pytest.raises(binding.ShapeTerraError) as e:
        lib.mesh_from_arrays(xyz, [0, 1, 3])
    assert e.value.status_name in ("ST_ERR_INVALID_MESH", "ST_ERR_INVALID_ARGUMENT")
    assert "3" in e.value.message
    with pytest.raises(binding.ShapeTerraError) as e:
        lib.mesh_from_arrays([0.0, float("nan"), 0.0] + xyz[3:], [0, 1, 2])
    assert e.value.status_name in ("ST_ERR_INVALID_MESH", "ST_ERR_INVALID_ARGUMENT")
    with pytest.raises(binding.ShapeTerraError, match="multiples of 3"):
        lib.mesh_from_arrays(xyz[:4], [0, 1, 2])
    with pytest.raises(binding.ShapeTerraError, match="non-negative"):
        lib.mesh_from_arrays(xyz, [0, 1, -2])


def test_out_of_range_parameters_name_the_parameter(lib):
    xyz, tris = cube()
    cases = [
        (binding.Params(similarity=1.5), "similarity"),
        (binding.Params(eigenpairs=0), "eigenpairs"),
        (binding.Params(eigen_tol=0.0), "eigen_tol"),
        (binding.Params(t_min=1.0, t_max=0.5), "t_min"),
        (binding.Params(mu=-1.0), "mu"),
        (binding.Params(edge_length=-2.0), "edge_length"),
        (binding.Params(region=[0, 10 ** 6]), "1000000"),
    ]
    for p, word in cases:
        with pytest.raises(binding.ShapeTerraError) as e:
            lib.recognize_arrays(xyz, tris, p)
        assert e.value.status_name == "ST_ERR_INVALID_ARGUMENT", word
        assert word in e.value.message, (word, e.value.message)
    with pytest.raises(binding.ShapeTerraError, match="sometimes"):
        lib.recognize_arrays(xyz, tris, binding.Params(refine="sometimes"))
    with pytest.raises(binding.ShapeTerraError, match="no_such_knob"):
        lib.recognize_arrays(xyz, tris, binding.Params(no_such_knob=1))


def test_the_error_message_is_the_failing_threads(lib):
    """st_last_error is thread-local: a failure in a worker thread is reported there, and the
    main thread's own last error is not overwritten."""
    with pytest.raises(binding.ShapeTerraError):
        lib.mesh_read("/nonexistent/main_thread.ply")
    main_msg = lib.last_error()
    seen = []

    def worker():
        try:
            lib.mesh_read("/nonexistent/worker_thread.ply")
        except binding.ShapeTerraError as e:
            seen.append(e.message)

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert "worker_thread.ply" in seen[0]
    assert "main_thread.ply" in main_msg and lib.last_error() == main_msg


def test_a_freed_mesh_is_refused(lib):
    xyz, tris = cube()
    m = lib.mesh_from_arrays(xyz, tris)
    m.close()
    m.close()  # idempotent
    with pytest.raises(binding.ShapeTerraError, match="already freed"):
        lib.recognize(m)


# -- cancel -----------------------------------------------------------------------------


def test_a_progress_callback_returning_false_cancels(lib):
    xyz, tris = cube()
    calls = []

    def progress(stage, fraction):
        calls.append((stage, fraction))
        return False

    t0 = time.monotonic()
    with pytest.raises(binding.CancelledError) as e:
        lib.recognize_arrays(xyz, tris, progress=progress)
    latency = time.monotonic() - t0
    print("cancel returned %.3f s after the first progress call" % latency)
    assert e.value.status_name == "ST_ERR_CANCELLED"
    assert len(calls) == 1
    assert 0.0 <= calls[0][1] <= 1.0 and calls[0][0]


def test_a_set_event_cancels(lib):
    xyz, tris = cube()
    ev = threading.Event()
    ev.set()
    with pytest.raises(binding.CancelledError):
        lib.recognize_arrays(xyz, tris, cancel=ev)


def test_progress_sees_the_stages_and_none_cancels_nothing(lib):
    xyz, tris = cube()
    calls = []
    report = lib.recognize_arrays(xyz, tris, progress=lambda s, f: calls.append((s, f)))
    assert report["schema"] == "shape-terra/report/v1"
    assert calls, "the library reports progress at least once"
    assert all(0.0 <= f <= 1.0 for _, f in calls)


def test_an_exception_in_the_callback_stops_the_run_and_is_raised(lib):
    xyz, tris = cube()

    def progress(stage, fraction):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        lib.recognize_arrays(xyz, tris, progress=progress)


def test_a_run_in_a_worker_thread_can_be_cancelled_from_another(lib, fixtures_dir):
    """The GUI's pattern: the library runs in a thread, the main thread sets the event; the run
    ends with CancelledError (or finishes first when the recognizer is quicker than the event)."""
    pts, tris = truthio.read_mesh(os.path.join(fixtures_dir, "block_top", "boss_circle.noisy.ply"))
    xyz = [c for p in pts for c in p]
    flat = [i for t in tris for i in t]
    ev = threading.Event()
    out = {}

    def work():
        try:
            out["report"] = lib.recognize_arrays(xyz, flat, cancel=ev)
        except binding.ShapeTerraError as e:
            out["error"] = e

    t = threading.Thread(target=work)
    t.start()
    time.sleep(0.05)
    ev.set()
    t0 = time.monotonic()
    t.join(30)
    print("worker stopped %.3f s after the cancel request" % (time.monotonic() - t0))
    assert not t.is_alive()
    assert isinstance(out.get("error"), binding.CancelledError) or "report" in out


# -- finding the library ----------------------------------------------------------------


def test_the_environment_variable_wins_and_must_exist(monkeypatch, tmp_path):
    monkeypatch.setenv(binding.ENV_VAR, str(tmp_path / "missing.so"))
    with pytest.raises(binding.LibraryNotFoundError, match="missing.so"):
        binding.find_library(preference="/somewhere/else.so")


def test_the_preference_comes_before_the_bundled_copy(monkeypatch, lib):
    monkeypatch.delenv(binding.ENV_VAR, raising=False)
    assert binding.find_library(preference=lib.path) == lib.path
    origins = [o for o, _ in binding.candidate_paths("x")]
    assert origins == ["preference setting", "copy bundled with the package"]


def test_no_library_anywhere_lists_what_was_tried(monkeypatch, tmp_path):
    monkeypatch.delenv(binding.ENV_VAR, raising=False)
    monkeypatch.setattr(binding, "BUNDLED_DIR", str(tmp_path))
    with pytest.raises(binding.LibraryNotFoundError) as e:
        binding.find_library(preference=str(tmp_path / "pref.so"))
    assert "pref.so" in str(e.value) and str(tmp_path) in str(e.value)


def test_a_library_without_the_abi_is_refused():
    import ctypes.util

    libm = ctypes.util.find_library("m")
    with pytest.raises(binding.LibraryNotFoundError, match="does not export st_version"):
        binding.Library(libm)


def test_the_binding_imports_nothing_from_freecad():
    import subprocess
    import sys

    addon = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = (
        "import sys; sys.path.insert(0, %r); import freecad.shape_terra; from shape_terra import binding; "
        "bad = [m for m in sys.modules if m.split('.')[0] in "
        "('FreeCAD', 'FreeCADGui', 'Part', 'Mesh', 'PySide', 'PySide2')]; "
        "print(bad); sys.exit(1 if bad else 0)" % addon
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_add_on_uses_the_python_package_s_binding_one_file():
    """One binding: the add-on reaches python/shape_terra/binding.py (through its link), and
    holds no copy of its own."""
    addon = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    repo = os.path.dirname(addon)
    want = os.path.realpath(os.path.join(repo, "python", "shape_terra", "binding.py"))
    assert os.path.realpath(binding.__file__) == want
    copies = []
    for root, dirs, files in os.walk(addon):  # os.walk does not follow the link
        copies += [os.path.join(root, f) for f in files if f == "binding.py"]
    assert copies == []
    import freecad.shape_terra as addon_pkg

    assert os.path.realpath(os.path.join(addon_pkg.ADDON_DIR, "shape_terra", "binding.py")) == want


def test_status_codes_match_the_header():
    """The binding's table is that of include/shape_terra.h (caught drift fails here)."""
    header = open(os.path.join(os.path.dirname(__file__), "..", "..", "include", "shape_terra.h")).read()
    codes = {int(v): k for k, v in re.findall(r"\b(ST_(?:OK|ERR_[A-Z_]+))\s*=\s*(\d+)", header)}
    assert codes == binding.STATUS_NAMES
    # every entry point the binding relies on is declared
    used = ["st_version", "st_last_error", "st_mesh_read", "st_mesh_from_arrays", "st_mesh_free",
            "st_params_default", "st_params_free", "st_params_set_json", "st_params_json",
            "st_params_set_region", "st_recognize", "st_report_json", "st_report_free"]
    for name in used:
        assert re.search(r"\b%s\s*\(" % name, header), name
