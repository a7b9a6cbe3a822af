"""End-to-end runs built on the layers below: the paper's reproduction and the comparison
of controllers (the sweeps are in :mod:`sea_impedance.sweep`)."""
