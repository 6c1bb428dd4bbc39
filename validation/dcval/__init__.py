"""Validation suite of the decoupled library: POV-Ray media comparisons,
extinction fits, and bias against the unbiased reference estimator.

Run the entry points with the system interpreter (Debian's numpy, scipy,
matplotlib and png modules), e.g. ``/usr/bin/python3 -m dcval.povray_compare``
with ``validation/`` on PYTHONPATH; the Makefile fragment validation/validation.mk
does exactly that.
"""
