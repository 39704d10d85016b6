"""The batch of ``shape-terra batch`` on a Dask distributed cluster: the files are hashed and
recognized on the workers, and the feature index (index-v1 SQLite) is written on the client.

    from dask.distributed import Client
    import shape_terra.dask

    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(...))
    summary = shape_terra.dask.batch(client, ["vault/", "quotes/**/*.stl"], "parts.sqlite", skip_heat=True)

Every step is the library's own, so the index equals the one ``shape-terra batch`` writes over
the same files with the same parameters (apart from ``seconds`` and the reports' ``timings_ms``
and row ids): the files selected and the paths recorded (:meth:`Library.list_inputs`, on the
client), each part's report or one-line error (:meth:`Library.recognize_part`, on a worker), and
the rows written with their features in one transaction each (:meth:`Index.insert_part`, on the
client). As in the batch: a rerun skips the files whose SHA-256 is indexed (and the same bytes
met twice are indexed once, under the first path in the listing order); failures become rows
with their error, and ``retry_errors`` recognizes them again; a killed client leaves whole parts
only, and a rerun goes on where it stopped.

The workers open the files by the paths the client lists, so the files must be visible under the
same paths on every worker (a shared or replicated file system), and each worker needs the
package (``pip install ./python``) or ``SHAPE_TERRA_LIB``.
"""

import hashlib
import os
import sys
import time

from . import binding

__all__ = ["batch"]


def _sha256(file):
    """Runs on a worker: the file's hex SHA-256, or ``None`` and the reason it cannot be read."""
    h = hashlib.sha256()
    try:
        with open(file, "rb") as f:
            for block in iter(lambda: f.read(1 << 16), b""):
                h.update(block)
    except OSError as e:
        return None, "%s: cannot read: %s" % (file, e.strerror or e)
    return h.hexdigest(), None


def _recognize(file, path, sha256, params):
    """Runs on a worker: the part's row (JSON text) as ``shape-terra batch`` makes it, and its
    status ("ok" or "error")."""
    import json

    row = binding.load().recognize_part(file, path, sha256, binding.Params(**params))
    return row, json.loads(row)["status"]


def _error_row(file, path, sha256, message):
    """The row of a part whose task failed on the cluster (a worker lost, say): an error row as
    the batch records a part whose recognition failed internally."""
    import json

    return json.dumps(
        {
            "path": path,
            "sha256": sha256,
            "seconds": 0.0,
            "status": "error",
            "error": "%s: internal error: %s" % (file, " ".join(str(message).split())),
            "report": None,
        }
    )


def _worker_threads(client):
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:
        return 1


def batch(client, paths, db, *, retry_errors=False, window=None, progress=None, quiet=False, **params):
    """Recognizes every mesh file that ``paths`` name (folders, files, glob patterns: the
    selection of ``shape-terra batch``) on the workers of ``client`` (a
    ``dask.distributed.Client``) and writes the feature index ``db`` (SQLite, index-v1) here.

    ``params``: the library's parameters by name, as for :func:`shape_terra.recognize_file`
    (``skip_heat=True``, ``method="paper"``, ...); ``threads`` (solver threads per part)
    defaults to 1, one part per worker thread. ``retry_errors``: recognize the parts recorded as
    failed again. ``window``: how many parts are in flight at once (default twice the cluster's
    threads), which bounds the memory the client holds. ``progress(done, total)`` is called
    after each part is written. Warnings (a pattern matching nothing, a file that cannot be
    read) go to standard error unless ``quiet``.

    Returns a summary ``dict``: ``indexed``, ``failed``, ``skipped`` (indexed before, or the
    same bytes as another input), ``unreadable``, ``seconds``. Raises
    :class:`~shape_terra.ShapeTerraError` for a missing input path, bad parameters or a
    database that cannot be written.
    """
    from dask.distributed import as_completed

    started = time.monotonic()
    lib = binding.load()
    params = dict(params)
    params.setdefault("threads", 1)
    lib.st_params_free(lib._make_params(binding.Params(**params)))  # refused here if bad

    def warn(message):
        if not quiet:
            print("shape-terra: warning: %s" % message, file=sys.stderr)

    inputs, warnings = lib.list_inputs([os.fspath(p) for p in paths])
    for w in warnings:
        warn(w)
    summary = {"indexed": 0, "failed": 0, "skipped": 0, "unreadable": 0}
    with lib.open_index(db) as index:
        if retry_errors:
            index.delete_errors()
        if index.params_differ(binding.Params(**params)):
            warn("%s: parts indexed before used other parameters; those are skipped, not recognized again" % db)
        # 1. Hash on the workers (they see the files), then skip what is indexed.
        hashes = client.gather(client.map(_sha256, [f for f, _ in inputs], pure=False))
        todo, seen = [], set()
        for (file, path), (sha, error) in zip(inputs, hashes):
            if sha is None:
                warn("%s (not indexed)" % error)
                summary["unreadable"] += 1
            elif sha in seen or index.contains(sha):
                summary["skipped"] += 1
            else:
                seen.add(sha)
                todo.append((file, path, sha))
        # 2. Recognize on the workers, a window at a time; write each row as it comes back.
        window = max(1, window or 2 * _worker_threads(client))
        total, done = len(todo), 0
        pending = iter(todo)
        running = {}

        def submit_next(queue):
            for file, path, sha in pending:
                fut = client.submit(_recognize, file, path, sha, params, pure=False)
                running[fut.key] = (file, path, sha)
                queue.add(fut)
                return

        queue = as_completed()
        for _ in range(window):
            submit_next(queue)
        for fut in queue:
            file, path, sha = running.pop(fut.key)
            try:
                row, status = fut.result()
            except Exception as e:  # the task itself failed on the cluster
                row, status = _error_row(file, path, sha, "%s: %s" % (type(e).__name__, e)), "error"
            fut.release()
            if index.insert_part(row):
                summary["failed" if status == "error" else "indexed"] += 1
            else:
                summary["skipped"] += 1
            done += 1
            if progress is not None:
                progress(done, total)
            submit_next(queue)
    summary["seconds"] = time.monotonic() - started
    return summary
