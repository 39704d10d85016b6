"""The Dask batch (``shape_terra.dask.batch``) on a LocalCluster of 2 worker processes writes the
index that ``shape-terra batch --jobs 2`` writes over the same folder: every part row and
feature row equal (by path; ids, ``seconds`` and the reports' ``timings_ms`` aside), the
malformed file's error row included; a rerun skips everything."""

import json
import os
import shutil
import sqlite3
import subprocess
import time

import pytest

distributed = pytest.importorskip("dask.distributed")

import shape_terra.dask  # noqa: E402

#: 10 fixture meshes of 5 families and variants, and one malformed file.
PARTS = [
    "combo/disk_mix.raw.ply",
    "combo/plate_mix.uniform2.ply",
    "through/through_circle.raw.ply",
    "through/through_slot.uniform2.ply",
    "through/disk_through_rect.noisy.ply",
    "nested/%s",
    "block_top/%s",
    "fillet/%s",
    "chamfer/%s",
    "draft/%s",
]
MALFORMED = "nastran_ctria3_missing_field.dat"


def pick(fixtures_dir, rel):
    if "%s" not in rel:
        return rel
    fam = rel.split("/")[0]
    names = sorted(n for n in os.listdir(os.path.join(fixtures_dir, fam)) if n.endswith(".raw.ply"))
    return "%s/%s" % (fam, names[0])


@pytest.fixture(scope="module")
def folder(tmp_path_factory, fixtures_dir, repo):
    d = tmp_path_factory.mktemp("dask") / "parts"
    for rel in PARTS:
        rel = pick(fixtures_dir, rel)
        os.makedirs(d / os.path.dirname(rel), exist_ok=True)
        shutil.copy(os.path.join(fixtures_dir, rel), d / rel)
    os.makedirs(d / "bad")
    shutil.copy(os.path.join(repo, "tests", "malformed", MALFORMED), d / "bad" / MALFORMED)
    return d


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def dump(db):
    """Part rows by path and feature rows by (path, feature), without timings and ids."""
    conn = sqlite3.connect(db)
    parts = {}
    for row in conn.execute(
        "SELECT path, sha256, status, error, vertices, faces, units, features, report FROM parts"
    ):
        report = row[8]
        if report is not None:
            r = json.loads(report)
            r.pop("timings_ms", None)
            report = r
        assert row[0] not in parts, "%s indexed twice" % row[0]
        parts[row[0]] = list(row[1:8]) + [report]
    features = {}
    for row in conn.execute(
        "SELECT p.path, f.feature, f.kind, f.through, f.dx, f.dy, f.dz, f.height, f.shape, f.area, "
        "f.dimensions, f.confidence FROM features f JOIN parts p ON p.id = f.part_id"
    ):
        features[row[0], row[1]] = row[2:]
    conn.close()
    return parts, features


def test_the_dask_batch_writes_the_index_of_the_local_batch(client, folder, cli, tmp_path, capsys):
    local_db, dask_db = str(tmp_path / "local.sqlite"), str(tmp_path / "dask.sqlite")
    t0 = time.monotonic()
    subprocess.run(
        [cli, "batch", str(folder), "--db", local_db, "--jobs", "2", "--threads", "1", "--skip-heat", "--quiet"],
        check=True,
    )
    t_local = time.monotonic() - t0
    summary = shape_terra.dask.batch(client, [str(folder)], dask_db, skip_heat=True, quiet=True)
    print("\nlocal batch (--jobs 2): %.2f s; Dask batch (2 workers): %.2f s; %s"
          % (t_local, summary["seconds"], summary))
    assert summary["indexed"] == len(PARTS) and summary["failed"] == 1
    assert summary["skipped"] == 0 and summary["unreadable"] == 0
    local, dask = dump(local_db), dump(dask_db)
    assert sorted(local[0]) == sorted(dask[0])
    assert len(local[0]) == len(PARTS) + 1
    for path in local[0]:
        assert dask[0][path] == local[0][path], path
    assert dask[1] == local[1]
    assert len(local[1]) > 10
    error = dask[0]["bad/" + MALFORMED]
    assert error[1] == "error" and MALFORMED in error[2]

    # A rerun skips what is indexed; retry_errors recognizes the failed part again.
    again = shape_terra.dask.batch(client, [str(folder)], dask_db, skip_heat=True, quiet=True)
    assert (again["indexed"], again["failed"], again["skipped"]) == (0, 0, len(PARTS) + 1)
    # Other parameters: the parts are skipped all the same, with the batch's warning.
    lib = shape_terra.load()
    with lib.open_index(dask_db) as index:
        assert not index.params_differ(shape_terra.Params(skip_heat=True, threads=3))
        assert index.params_differ(shape_terra.Params(skip_heat=True, similarity=0.9))
    capsys.readouterr()
    other = shape_terra.dask.batch(client, [str(folder)], dask_db, skip_heat=True, similarity=0.9)
    assert other["skipped"] == len(PARTS) + 1
    assert "used other parameters" in capsys.readouterr().err
    retried = shape_terra.dask.batch(client, [str(folder)], dask_db, skip_heat=True, quiet=True, retry_errors=True)
    assert (retried["indexed"], retried["failed"], retried["skipped"]) == (0, 1, len(PARTS))
    assert dump(dask_db) == dask


def test_the_dask_batch_with_the_heat_stages_too(client, folder, cli, tmp_path):
    """The heat stages run (heat_stages always) on two parts: the same rows as the local batch."""
    sub = tmp_path / "two"
    sub.mkdir()
    for rel in ["combo/disk_mix.raw.ply", "through/through_circle.raw.ply"]:
        shutil.copy(folder / rel, sub / os.path.basename(rel))
    local_db, dask_db = str(tmp_path / "local.sqlite"), str(tmp_path / "dask.sqlite")
    subprocess.run(
        [cli, "batch", str(sub), "--db", local_db, "--jobs", "2", "--threads", "1", "--heat-stages", "always", "--quiet"],
        check=True,
    )
    summary = shape_terra.dask.batch(client, [str(sub / "*.ply")], dask_db, quiet=True, heat_stages="always")
    assert summary["indexed"] == 2
    local, dask = dump(local_db), dump(dask_db)
    # the pattern records the paths as matched, the folder relative to it
    assert {os.path.basename(p) for p in dask[0]} == set(local[0])
    assert {os.path.basename(p): v for p, v in dask[0].items()}.keys() == local[0].keys()
    for p, v in dask[0].items():
        want = local[0][os.path.basename(p)]
        v, want = list(v), list(want)
        assert v[-1]["params"]["heat_stages"] == "always"
        assert not any("did not run" in w for w in v[-1].get("warnings", []))
        v[-1]["input"]["path"] = want[-1]["input"]["path"] = ""
        assert v == want


def test_bad_input_is_refused_with_the_library_s_message(client, tmp_path):
    with pytest.raises(shape_terra.ShapeTerraError, match="no such file or folder"):
        shape_terra.dask.batch(client, [str(tmp_path / "missing")], str(tmp_path / "x.sqlite"))
    with pytest.raises(shape_terra.ShapeTerraError, match="similarity"):
        shape_terra.dask.batch(client, [str(tmp_path)], str(tmp_path / "x.sqlite"), similarity=9.0)
