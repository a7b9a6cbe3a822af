"""End-to-end runs built on the layers below: the paper's reproduction, the comparison
of controllers, the design sweeps on Dask (:mod:`.sweep`) and the design options every
command and sweep point designs through (:mod:`.design_options`)."""
