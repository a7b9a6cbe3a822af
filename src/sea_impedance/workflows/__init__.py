"""End-to-end runs built on the layers below: the paper's reproduction, the comparison
of controllers, the design sweeps on Dask (:mod:`.sweep`) and the declared design request
every command, sweep point and script designs through (:mod:`.request`)."""
