"""Layout of the flat parameter vector that the kernels read.

Kernels take plain arrays; this module is the one place that says which slot holds what.
"""

STATE_NAMES = ("x_b", "dx_b", "theta", "dtheta", "x_f", "dx_f", "x_r", "dx_r")
STATE_UNITS = ("m", "m/s", "rad", "rad/s", "m", "m/s", "m", "m/s")
N_STATE = 8
DISPLACEMENT_NAMES = ("x_b", "theta", "x_f", "x_r")  # the four panels' variables

# Physical parameters, in this order (Table 2 symbols).
PHYSICAL = (
    "m_b", "J", "m_f", "m_r", "l_f", "l_r",
    "k_f1", "k_r1", "n_f1", "n_r1",
    "k_f2", "k_r2", "n_f2", "n_r2",
    "c_f1", "c_r1", "c_f2u", "c_f2d", "c_r2u", "c_r2d",
)  # fmt: skip
(M_B, J_, M_F, M_R, L_F, L_R, K_F1, K_R1, N_F1, N_R1, K_F2, K_R2, N_F2, N_R2,
 C_F1, C_R1, C_F2U, C_F2D, C_R2U, C_R2D) = range(len(PHYSICAL))  # fmt: skip
G = 20  # gravity as the kernel uses it (0 for the laws measured from equilibrium)
S_F, S_R, T_F, T_R = 21, 22, 23, 24  # static spring and tyre compressions (preloaded law)
INV_MB, INV_J, INV_MF, INV_MR = 25, 26, 27, 28  # reciprocal masses and inertia
UNILATERAL = 29  # 1.0: tyres push but never pull (preloaded law); 0.0: bilateral tyres
GAIN0 = 30  # 2 x 8 active-force gain matrix, row-major: u_f = -G[0] @ y, u_r = -G[1] @ y
# Bump and rebound stops: clearances (m; inf: no stop), then the stop's force-compression table
# (knots from 0 m / 0 N) with its shape-preserving (PCHIP) slopes; front and rear share it.
STOP0 = GAIN0 + 2 * N_STATE
STOP_JOUNCE, STOP_REBOUND = STOP0, STOP0 + 1
N_STOP_KNOTS = 7
STOP_X = STOP0 + 2  # N_STOP_KNOTS compressions (m)
STOP_F = STOP_X + N_STOP_KNOTS  # forces (N)
STOP_M = STOP_F + N_STOP_KNOTS  # slopes dF/dx (N/m)
# The physical range: a run whose displacement passes X_LIMIT (m) or whose pitch passes
# THETA_LIMIT (rad) has left it. Values of the vehicle; the pitch limit may not pass
# THETA_VALID, where the kernels' polynomial sine and cosine stop being exact.
X_LIMIT = STOP_M + N_STOP_KNOTS
THETA_LIMIT = X_LIMIT + 1
THETA_VALID = 0.5
N_PARAM = THETA_LIMIT + 1

# The force laws differ only in data: spring force -k spow(S - D), tyre force k spow(T - e) - c e'
# with S, T the static compressions (preloaded) or 0 (equilibrium, linear), gravity g or 0,
# and unilateral or bilateral tyres. So one branch-free kernel serves them all.

# How the kernel evaluates the power laws.
POW_FAST = 0  # n_1 = 1.25 and n_2 = 1.5 exactly: square roots
POW_GENERAL = 1  # x ** n
POW_LINEAR = 2  # n = 1
