"""The paper's hump field as plain numbers (Section 2): the defaults of ``HumpField`` and of the
command line's road flags, importable without numpy (every command's ``--help`` shows them)."""

HUMP_HEIGHT = 0.015  # h [m]
HUMP_LENGTH = 0.5  # S1 [m]
HUMP_GAP = 0.5  # S2 [m]
