"""Running the two renderers, timed, with errors that say what to do."""

from __future__ import annotations

import os
import shutil
import subprocess
import time


class ToolMissing(RuntimeError):
    """A required program is not installed or not built."""


def require_povray() -> str:
    path = shutil.which("povray")
    if not path:
        raise ToolMissing("POV-Ray (the Debian package 'povray') is not installed: run 'make deps'")
    return path


def require_file(path: str, what: str) -> str:
    if not os.path.exists(path):
        raise ToolMissing(f"{what} '{path}' does not exist: build it with 'make'")
    return path


def run_povray(pov_path: str, png_path: str, width: int, height: int, threads: int = 2) -> float:
    """Render pov_path to a 16-bit linear PNG; returns the wall time in seconds.
    -A: no anti-aliasing (one ray through each pixel centre); -D: no display;
    +FN16 File_Gamma=1.0: linear 16-bit PNG."""
    povray = require_povray()
    pov_path = os.path.abspath(pov_path)
    png_path = os.path.abspath(png_path)
    args = [povray, "-D", "-A", "+FN16", "File_Gamma=1.0", f"+W{width}", f"+H{height}", f"+WT{threads}",
            "-GA", f"+I{pov_path}", f"+O{png_path}"]
    start = time.monotonic()
    run = subprocess.run(args, capture_output=True, text=True, cwd=os.path.dirname(os.path.abspath(pov_path)))
    seconds = time.monotonic() - start
    if run.returncode != 0 or not os.path.exists(png_path):
        tail = "\n".join((run.stderr or run.stdout).strip().splitlines()[-15:])
        raise RuntimeError(f"povray failed on {pov_path} (exit {run.returncode}):\n{tail}")
    return seconds


def run_dcrender(dcrender: str, scene_path: str, exr_path: str, plugin_path: str, seed: int,
                 threads: int = 2) -> float:
    """Render a dcrender scene to OpenEXR; returns the wall time in seconds."""
    require_file(dcrender, "dcrender")
    args = [dcrender, scene_path, "-o", exr_path, "-q", "-t", str(threads), "--seed", str(seed),
            "--plugin-path", plugin_path]
    start = time.monotonic()
    run = subprocess.run(args, capture_output=True, text=True)
    seconds = time.monotonic() - start
    if run.returncode != 0 or not os.path.exists(exr_path):
        raise RuntimeError(f"dcrender failed on {scene_path} (exit {run.returncode}): {run.stderr.strip()}")
    return seconds


def run_dcrender_many(dcrender: str, jobs, plugin_path: str, threads: int = 2):
    """Run several dcrender jobs (scene_path, exr_path, seed) at once, sharing
    the threads between them (small images are one tile, so one render
    cannot use two threads); returns the wall time of each."""
    require_file(dcrender, "dcrender")
    per = max(1, threads // max(1, len(jobs)))
    procs = []
    for scene_path, exr_path, seed in jobs:
        args = [dcrender, scene_path, "-o", exr_path, "-q", "-t", str(per), "--seed", str(seed),
                "--plugin-path", plugin_path]
        procs.append((time.monotonic(), subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                          text=True), scene_path, exr_path))
    seconds, errors = [], []
    for start, proc, scene_path, exr_path in procs:
        _, err = proc.communicate()
        seconds.append(time.monotonic() - start)
        if proc.returncode != 0 or not os.path.exists(exr_path):
            errors.append(f"dcrender failed on {scene_path} (exit {proc.returncode}): {err.strip()}")
    if errors:
        raise RuntimeError("; ".join(errors))
    return seconds
