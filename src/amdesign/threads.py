"""The environment of one BLAS/OpenMP thread, which amdesign's processes run with.

amdesign runs its own parallel work (the workspace sweep's blocks, the optimiser's worker
processes), and its numpy work is elementwise or on 3 × 3 matrices: a BLAS thread pool
only adds start-up and threads that compete with amdesign's own. The variables are read
when numpy and scipy load their BLAS, so they must be set before that: by the console
entry point (:mod:`amdesign.cli.entry`) for the command line, by the optimiser
(:mod:`amdesign.optimize.execution`) for the worker processes it starts. No imports.
"""

SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                     "MKL_NUM_THREADS": "1"}
"""Variable -> value: one thread for OpenMP, OpenBLAS and MKL."""
