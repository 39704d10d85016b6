"""The package's two functions against the library's command line, and its errors."""

import json
import os
import subprocess

import numpy as np
import pytest

import shape_terra
from shape_terra import binding

import truth as truthio  # scripts/fixtures/truth.py: a plain-python PLY reader


def comparable(report):
    r = dict(report)
    r.pop("timings_ms", None)
    return r


def cli_report(cli, path, *flags):
    out = subprocess.run([cli, "recognize", path, "--json", "-", *flags], capture_output=True, check=True)
    return json.loads(out.stdout)


def test_the_package_is_the_installed_one_with_its_bundled_library():
    if not os.environ.get("SHAPE_TERRA_EXPECT_INSTALLED"):
        pytest.skip("set SHAPE_TERRA_EXPECT_INSTALLED=1 to check the pip-installed package")
    assert "site-packages" in shape_terra.__file__, shape_terra.__file__
    assert binding.ENV_VAR not in os.environ
    lib = binding.find_library()
    assert lib == os.path.join(binding.BUNDLED_DIR, binding.LIB_NAME)
    assert os.path.isfile(lib)


def test_version_is_the_crate_version(repo):
    import re

    cargo = open(os.path.join(repo, "Cargo.toml")).read()
    want = re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)
    assert shape_terra.library_version() == want
    assert shape_terra.__version__ == want


def test_recognize_file_gives_the_report_of_the_cli(cli, fixtures_dir):
    path = os.path.join(fixtures_dir, "combo", "disk_mix.raw.ply")
    got = shape_terra.recognize_file(path, skip_heat=True)
    want = cli_report(cli, path, "--skip-heat")
    assert comparable(got) == comparable(want)
    assert len(got["features"]) > 0
    # the default, and with the heat stages run whatever the faces explain
    path = os.path.join(fixtures_dir, "through", "through_circle.raw.ply")
    assert comparable(shape_terra.recognize_file(path)) == comparable(cli_report(cli, path))
    got = shape_terra.recognize_file(path, heat_stages="always")
    assert comparable(got) == comparable(cli_report(cli, path, "--heat-stages", "always"))
    assert got["params"]["heat_stages"] == "always"


def test_recognize_arrays_takes_numpy_rows_sequences_and_flat_alike(fixtures_dir):
    path = os.path.join(fixtures_dir, "combo", "disk_mix.raw.ply")
    mesh = truthio.read_ply(path)
    pts = np.asarray(mesh["points"] if isinstance(mesh, dict) else mesh[0], dtype=float)
    tris = np.asarray(mesh["triangles"] if isinstance(mesh, dict) else mesh[1], dtype=np.int64)
    assert pts.ndim == 2 and pts.shape[1] == 3 and tris.shape[1] == 3
    from_file = comparable(shape_terra.recognize_file(path, skip_heat=True))
    from_file["input"] = dict(from_file["input"], path="")
    for p, t in [
        (pts, tris),
        (pts, tris.astype(np.uint32)),
        (pts.tolist(), tris.tolist()),
        (pts.reshape(-1), tris.reshape(-1).tolist()),
        (tuple(map(tuple, pts.tolist())), tris.reshape(-1)),
    ]:
        got = comparable(shape_terra.recognize_arrays(p, t, skip_heat=True))
        assert got == from_file
    # float32 coordinates are promoted, not refused
    got = shape_terra.recognize_arrays(pts.astype(np.float32), tris, skip_heat=True)
    assert got["input"]["faces"] == len(tris)


def test_parameters_are_the_library_s_and_reach_it(cli):
    want = json.loads(subprocess.run([cli, "params"], capture_output=True, check=True).stdout)
    want.pop("region_vertices", None)
    assert shape_terra.defaults() == want
    r = shape_terra.recognize_arrays(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        skip_heat=True, similarity=0.9, planar_tolerance_deg=10.0,
    )
    assert r["params"]["similarity"] == 0.9 and r["params"]["skip_heat"] is True
    assert r["params"]["planar_tolerance_deg"] == 10.0


def test_errors_carry_the_library_s_message(tmp_path, repo):
    with pytest.raises(shape_terra.ShapeTerraError, match="no_such_param") as e:
        shape_terra.recognize_file(os.path.join(repo, "fixtures", "combo", "disk_mix.raw.ply"), no_such_param=1)
    assert e.value.status_name == "ST_ERR_INVALID_ARGUMENT"
    with pytest.raises(shape_terra.ShapeTerraError, match="similarity"):
        shape_terra.recognize_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], similarity=7.0)
    missing = str(tmp_path / "missing.stl")
    with pytest.raises(shape_terra.ShapeTerraError) as e:
        shape_terra.recognize_file(missing)
    assert e.value.status_name == "ST_ERR_IO" and "missing.stl" in e.value.message
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(shape_terra.ShapeTerraError) as e:
        shape_terra.recognize_file(str(bad))
    assert "bad.obj" in e.value.message
    with pytest.raises(shape_terra.ShapeTerraError, match=r"shape \(n, 3\)"):
        shape_terra.recognize_arrays(np.zeros((4, 2)), np.zeros((1, 3), dtype=int))
    with pytest.raises(shape_terra.ShapeTerraError, match="integers"):
        shape_terra.recognize_arrays(np.zeros((4, 3)), np.zeros((1, 3)))
    with pytest.raises(shape_terra.ShapeTerraError, match="non-negative"):
        shape_terra.recognize_arrays(np.zeros((4, 3)), np.array([[0, 1, -1]]))
    with pytest.raises(shape_terra.ShapeTerraError, match="3 numbers"):
        shape_terra.recognize_arrays([[0, 0, 0], [1, 0]], [[0, 1, 2]])


def test_cancel_and_progress(repo):
    import threading

    path = os.path.join(repo, "fixtures", "combo", "disk_mix.raw.ply")
    seen = []
    shape_terra.recognize_file(path, skip_heat=True, progress=lambda s, f: seen.append(s) or True)
    assert "features" in seen
    with pytest.raises(shape_terra.CancelledError):
        shape_terra.recognize_file(path, progress=lambda s, f: False)
    ev = threading.Event()
    ev.set()
    with pytest.raises(shape_terra.CancelledError):
        shape_terra.recognize_file(path, cancel=ev)


def test_machining_fields_read_as_given_and_none_when_absent(fixtures_dir):
    """report-v1's class, open ends and hole: the report's values, None where it has none (the
    recognizer does not set them on every feature yet), and in words for tables."""
    bare = {"kind": "pocket"}
    assert (shape_terra.feature_class(bare), shape_terra.open_ends(bare), shape_terra.hole(bare)) == (None, None, None)
    assert shape_terra.class_text(bare) == "pocket"
    bore = {"kind": "pocket", "class": "hole",
            "hole": {"type": "counterbore", "diameter": 6.6, "depth": 20.0, "bottom": "through"}}
    assert shape_terra.feature_class(bore) == "hole"
    assert shape_terra.hole(bore)["diameter"] == 6.6
    assert shape_terra.class_text(bore) == "hole (counterbore)"
    slot = {"kind": "pocket", "class": "slot", "open_ends": 2}
    assert shape_terra.open_ends(slot) == 2
    assert shape_terra.class_text(slot) == "slot (2 open ends)"
    assert shape_terra.class_text(dict(slot, open_ends=1)) == "slot (1 open end)"
    assert shape_terra.class_text({"kind": "protrusion", "class": "boss"}) == "boss"
    # On a recognized part, each helper gives the report's own field.
    report = shape_terra.recognize_file(os.path.join(fixtures_dir, "combo", "disk_mix.raw.ply"), skip_heat=True)
    for f in report["features"]:
        assert shape_terra.feature_class(f) == f.get("class")
        assert shape_terra.open_ends(f) == f.get("open_ends")
        assert shape_terra.hole(f) == f.get("hole")
        assert shape_terra.class_text(f).split(" ")[0] == f.get("class", f["kind"])
