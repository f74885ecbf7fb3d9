"""Dynamics (paper section 6): the soft branches' control chains stepped by springs, a pull
to the rest pose, friction against the water, the ambient surge and flow sources, with
collisions inside each individual (kernels.py, compiled with numba; solver.py steps them in
fixed substeps, so the state at a time does not depend on the frames drawn before it).
"""
