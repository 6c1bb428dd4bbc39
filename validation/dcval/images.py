"""Image input for the validation: 16-bit linear PNG (POV-Ray's +FN16
File_Gamma=1.0) through pypng, and OpenEXR (dcrender) through the
exr_to_npy helper built from validation/images/exr_to_npy.cpp with the
OpenEXR library."""

from __future__ import annotations

import os
import subprocess
import tempfile

import numpy as np
import png  # Debian python3-png

# Half a code of a 16-bit PNG: the largest rounding error of a stored value.
PNG16_HALF_CODE = 0.5 / 65535.0


def read_png16(path: str) -> np.ndarray:
    """An RGB 16-bit PNG as float64 in [0, 1], shape (H, W, 3). Refuses
    anything else: the comparison relies on linear 16-bit data."""
    reader = png.Reader(filename=path)
    width, height, rows, info = reader.read()
    if info["bitdepth"] != 16 or info["planes"] not in (3, 4) or info["greyscale"]:
        raise ValueError(f"{path}: expected a 16-bit RGB PNG, got bit depth {info['bitdepth']}, "
                         f"{info['planes']} planes")
    gamma = info.get("gamma")
    if gamma is not None and abs(gamma - 1.0) > 1e-6:
        raise ValueError(f"{path}: gAMA is {gamma}, expected 1.0 (render with File_Gamma=1.0)")
    data = np.vstack([np.asarray(r, dtype=np.uint16) for r in rows]).reshape(height, width, info["planes"])
    return data[..., :3].astype(np.float64) / 65535.0


def read_exr(path: str, converter: str) -> np.ndarray:
    """R, G, B of an OpenEXR image as float64, shape (H, W, 3)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "image.npy")
        run = subprocess.run([converter, path, out], capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"{converter} {path}: {run.stderr.strip()}")
        return np.load(out).astype(np.float64)
