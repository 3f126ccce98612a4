"""hfdraco_tiles with the tile encodes on Dask (docs/tiles.md, "On Dask").

    python3 -m hfdraco.tiles IN OUT_DIR --memory-mb N [--workers K | --scheduler ADDRESS]
                             [--bpp X] [--tile-points N] [--margin D] [--scale S|auto]
                             [--seams overlap|own] [--quiet] [--tiles-binary PATH]

This process runs the split (``hfdraco_tiles -phase split``: passes 1-3, spill files and the plan
in OUT_DIR/.work), submits one Dask task per octree node (each runs ``hfdraco_tiles -phase encode
OUT_DIR -node N`` on a worker), waits for all, and runs the write (``-phase write``: tileset.json,
atomically; .work removed). The output is byte-identical to ``hfdraco_tiles IN OUT_DIR`` with the
same flags. ``--workers K`` starts a LocalCluster of K worker processes of one thread each;
``--scheduler ADDRESS`` joins an existing cluster, whose workers must see OUT_DIR and the
hfdraco_tiles binary at the same paths as this process (a shared filesystem).

A task is retried twice if it raises, and Dask reschedules the task of a worker that died. On any
failure: a message, exit status 1, no tileset.json, and no .work or tiles folder.

Requires python3-distributed (Debian). ``--memory-mb`` is the budget of each process (the split
here, and every tile encode on its worker), as with hfdraco_tiles -threads 1.
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

__all__ = ["main", "find_tiles_binary", "run"]

# Test hooks (tests/python/test_tiles_dask.py): the first task to see this file missing creates it
# and kills its own worker process; and a node whose encode raises every time.
_KILL_ONCE_ENV = "HFDRACO_TILES_TEST_KILL_ONCE"
_FAIL_NODE_ENV = "HFDRACO_TILES_TEST_FAIL_NODE"


class TilesError(RuntimeError):
    """A phase of the tiler failed (its message says which and why)."""


def find_tiles_binary(explicit=None):
    """The hfdraco_tiles program: `explicit`, $HFDRACO_TILES, $HFDRACO_BIN_DIR/hfdraco_tiles, the
    build tree's bin/ beside python/ (build/python/hfdraco -> build/bin), or the PATH."""
    candidates = []
    if explicit:
        candidates.append(explicit)
    if os.environ.get("HFDRACO_TILES"):
        candidates.append(os.environ["HFDRACO_TILES"])
    if os.environ.get("HFDRACO_BIN_DIR"):
        candidates.append(os.path.join(os.environ["HFDRACO_BIN_DIR"], "hfdraco_tiles"))
    here = os.path.dirname(os.path.abspath(__file__))
    candidates.append(os.path.join(here, "..", "..", "bin", "hfdraco_tiles"))
    on_path = shutil.which("hfdraco_tiles")
    if on_path:
        candidates.append(on_path)
    for path in candidates:
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return os.path.abspath(path)
    if explicit:
        raise TilesError("hfdraco_tiles not found or not executable: %r" % explicit)
    raise TilesError("hfdraco_tiles not found (give --tiles-binary, or set HFDRACO_TILES or "
                     "HFDRACO_BIN_DIR, or put it on the PATH)")


def _die_with_parent():
    """preexec_fn of the encodes (Linux): the encode is killed if its worker dies, so that a
    retried task never races an orphan writing the same files."""
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:  # noqa: BLE001 (not Linux: best effort)
        pass


def _run_phase(args, tied_to_parent=False):
    """Runs hfdraco_tiles; its stdout, or TilesError with its message."""
    result = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_die_with_parent if tied_to_parent else None)
    if result.returncode != 0:
        message = (result.stderr.strip() or result.stdout.strip() or
                   "exit status %d" % result.returncode)
        raise TilesError(message)
    return result.stdout


def _stop_marker(out_dir):
    return os.path.join(out_dir, ".work", "stop")


def _encode_node(binary, out_dir, node):
    """One Dask task: the encode phase of one node (on a worker; OUT_DIR shared). Returns the
    node, or -1 when the run has failed meanwhile (the stop marker) and it was not encoded."""
    if os.path.exists(_stop_marker(out_dir)):
        return -1
    kill_marker = os.environ.get(_KILL_ONCE_ENV)
    if kill_marker:
        try:
            fd = os.open(kill_marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)  # this worker dies mid-task
    if os.environ.get(_FAIL_NODE_ENV) == str(node):
        raise TilesError("tile %d: failure injected by %s" % (node, _FAIL_NODE_ENV))
    _run_phase([binary, "-phase", "encode", out_dir, "-node", str(node), "-quiet"],
               tied_to_parent=True)
    return node


def _tiler_flags(options):
    flags = ["-memory_mb", str(options.memory_mb)]
    for name, flag in (("bpp", "-bpp"), ("tile_points", "-tile_points"), ("margin", "-margin"),
                       ("scale", "-scale"), ("seams", "-seams")):
        value = getattr(options, name)
        if value is not None:
            flags += [flag, str(value)]
    return flags


def run(options, log=None):
    """Split here, encode on Dask, write here. Returns the write phase's summary; raises
    TilesError (after removing .work, tiles and any tileset.json) on failure."""
    def say(line):
        if log:
            log(line)

    binary = find_tiles_binary(options.tiles_binary)
    out_dir = os.path.abspath(options.out_dir)
    start = time.monotonic()
    # The split cleans up after itself when it fails (and removes an earlier tileset.json).
    try:
        split = _run_phase([binary, "-phase", "split", options.input, out_dir, "-quiet"] +
                           _tiler_flags(options))
    except TilesError as error:
        raise TilesError("split failed: %s" % error) from None
    try:
        with open(os.path.join(out_dir, ".work", "plan.json")) as f:
            nodes = len(json.load(f)["nodes"])
        say("split: %s, %d tile jobs (%.1f s)" % (split.strip(), nodes, time.monotonic() - start))

        from dask.distributed import Client, LocalCluster, as_completed, wait

        cluster = None
        if options.scheduler:
            try:
                client = Client(options.scheduler, timeout="20s")
            except (OSError, TimeoutError) as error:
                raise TilesError("cannot reach the Dask scheduler %s: %s" %
                                 (options.scheduler, error)) from None
        else:
            cluster = LocalCluster(n_workers=options.workers, threads_per_worker=1,
                                   processes=True, memory_limit=0, dashboard_address=None)
            client = Client(cluster)
        try:
            encode_start = time.monotonic()
            futures = client.map(_encode_node, [binary] * nodes, [out_dir] * nodes,
                                 list(range(nodes)), pure=False, retries=2)
            done = 0
            failure = None
            for future in as_completed(futures):
                if future.status != "finished":
                    try:
                        future.result()
                    except Exception as error:  # noqa: BLE001 (a task's own error, reported)
                        failure = error
                    else:
                        failure = TilesError("a task ended as %s" % future.status)
                    break
                done += 1
                say("tile %d/%d: node %d" % (done, nodes, future.result()))
            if failure is not None:
                # The jobs not started return at once; those running finish (they would
                # otherwise write into OUT_DIR after the clean-up); then nothing is left.
                with open(_stop_marker(out_dir), "w"):
                    pass
                wait(futures)
                raise TilesError("tile encode failed: %s" % failure)
            say("encode: %d tiles on Dask in %.1f s" % (nodes, time.monotonic() - encode_start))
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        written = _run_phase([binary, "-phase", "write", out_dir])
    except BaseException:
        subprocess.run([binary, "-phase", "abort", out_dir], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        raise
    say("total %.1f s" % (time.monotonic() - start))
    return written


def _parser():
    parser = argparse.ArgumentParser(
        prog="python3 -m hfdraco.tiles",
        description="hfdraco_tiles with the tile encodes on Dask: same output bytes "
                    "(docs/tiles.md). OUT_DIR and the hfdraco_tiles binary must be at the same "
                    "paths on every worker.")
    parser.add_argument("input", metavar="IN", help="point cloud (PLY or LAS)")
    parser.add_argument("out_dir", metavar="OUT_DIR", help="gets tileset.json and tiles/")
    parser.add_argument("--memory-mb", type=int, required=True,
                        help="memory budget of each process (hfdraco_tiles -memory_mb)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None,
                       help="start a LocalCluster of K worker processes, 1 thread each "
                            "(default 2)")
    where.add_argument("--scheduler", default=None,
                       help="address of an existing Dask scheduler (tcp://host:8786)")
    parser.add_argument("--bpp", type=float, default=None, help="bits per point of each tile")
    parser.add_argument("--tile-points", type=int, default=None, help="most points of a leaf")
    parser.add_argument("--margin", type=float, default=None, help="neighbour margin")
    parser.add_argument("--scale", default=None, help="height-field grid density or auto")
    parser.add_argument("--seams", choices=("overlap", "own"), default=None)
    parser.add_argument("--tiles-binary", default=None, help="path of hfdraco_tiles")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    return parser


def main(argv=None):
    options = _parser().parse_args(argv)
    if options.workers is None and not options.scheduler:
        options.workers = 2
    if options.workers is not None and options.workers < 1:
        print("hfdraco.tiles: --workers must be at least 1", file=sys.stderr)
        return 2
    if options.memory_mb < 1:
        print("hfdraco.tiles: --memory-mb must be a positive integer", file=sys.stderr)
        return 2
    try:
        import dask.distributed  # noqa: F401 (checked before the split runs)
    except ImportError as error:
        print("hfdraco.tiles: dask.distributed is not installed (Debian package "
              "python3-distributed): %s" % error, file=sys.stderr)
        return 1
    log = None if options.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    try:
        summary = run(options, log)
    except TilesError as error:
        print("hfdraco.tiles: %s" % error, file=sys.stderr)
        return 1
    except Exception as error:  # noqa: BLE001 (Dask's own failures: one line, status 1)
        print("hfdraco.tiles: %s: %s" % (type(error).__name__, error), file=sys.stderr)
        return 1
    sys.stdout.write(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
