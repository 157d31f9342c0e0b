"""Names the command line needs to build its options, without loading the numerics."""

# sweep modes of ``constant_sweep`` / ``pass_sweep``
MODES = ("independent", "up", "down", "accelerate", "decelerate")

# chaos-map parameter -> (object it belongs to, field, unit)
MAP_PARAMETERS = {
    "hump-height": ("road", "h", "m"), "hump-length": ("road", "S1", "m"),
    "gap": ("road", "S2", "m"), "ramp": ("road", "a", "m"),
    "c-f2u": ("vehicle", "c_f2u", "N s/m"), "c-f2d": ("vehicle", "c_f2d", "N s/m"),
    "k-f2": ("vehicle", "k_f2", "N/m^n"), "k-f1": ("vehicle", "k_f1", "N/m^n"),
    "m-b": ("vehicle", "m_b", "kg"),
}  # fmt: skip
