"""Names of the discrete choices: damping laws and distance norms.

They live apart from the modules that implement them (:mod:`.damping`, :mod:`.recurrence`, which
load numba kernels) so that the command line can list them in its ``--help`` and
``bearing-app serve`` can hand over to ``panel serve`` without loading any kernel.
"""

#: Damping-law names, in the order of their integer codes inside the kernels.
LAW_NAMES = ("constant", "stepped", "linear", "table")

#: Distance names accepted by ``metric``, in the order of their codes inside the kernels.
METRICS = ("euclidean", "max", "manhattan")
