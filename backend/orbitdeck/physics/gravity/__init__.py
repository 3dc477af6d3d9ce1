"""Lunar spherical-harmonic gravity: field files, coefficient-space derivatives, compiled kernels."""
