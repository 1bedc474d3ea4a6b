"""Layout of the flat arrays the compiled engine flies (``P`` floats, ``I`` ints, ``T`` tables).

A mission compiles (``lhvts.core.compile``) to three arrays so the engine needs no Python objects:
``P`` holds every numeric scalar a study may vary (Monte Carlo gives each flight its own ``P``),
``I`` the structure (codes, offsets), ``T`` the packed tables (``lhvts.core.tables``).
Module-level ints are compile-time constants for numba.
"""

# ---- P: global block
P_A = 0            # Earth radius in the equatorial plane (WGS84 a, or the sphere's radius)
P_GM = 1
P_J2 = 2
P_OMEGA = 3        # Earth rotation rate, 0 when rotation is off
P_G0 = 4           # constant gravity
P_RHO0 = 5         # exponential atmosphere
P_HS = 6
P_ALT0 = 7         # launch / initial altitude
P_ELEV0 = 8        # rail / initial axis elevation, deg (NaN: along the air-relative velocity)
P_RAIL = 9         # rail length
P_DIR = 10         # +1 east, -1 west
P_VE0 = 11         # initial Earth-relative east / up velocity
P_VU0 = 12
P_PITCH0 = 13      # initial pitch rate, deg/s, positive nose-up
P_STEP = 14
P_OUTSTEP = 15
P_TMAX = 16
P_RTOL = 17
P_ATOL = 18
P_WMACH = 19       # activation window
P_WALTMIN = 20
P_WALTMAX = 21
P_NG = 24

# ---- P: per stage (base = P_NG + k * PS)
S_INERT = 0
S_PROP = 1
S_TSCALE = 2
S_AEXIT = 3
S_ISP = 4          # NaN when burned in proportion to impulse
S_ISPG0 = 5
S_CTHRUST = 6      # constant thrust, NaN when a table
S_ITABLE = 7       # impulse of the (unscaled) thrust table, derived
S_SREF = 8
S_CDSCALE = 9
S_CLSCALE = 10
S_CLALPHA = 11
PS = 12

# ---- P: per event (base = P_NG + NS*PS + e * PE), per action (after the events)
E_VALUE = 0
E_DELAY = 1
PE = 2
A_VALUE = 0
PA = 1

# ---- I: global block
I_NS = 0
I_NE = 1
I_NA = 2
I_GRAV = 3
I_ATM = 4
I_WIND = 5         # T offset of the wind table, -1 if none
I_PROG = 6         # T offset of the pitch program, -1 if none
I_START = 7        # 0 on a rail, 1 from a state
I_DYN0 = 8         # dynamics at start
I_METHOD = 9       # 0 rk4, 1 adaptive
I_FRAME = 10       # turning frame: 0 air, 1 inertial, 2 trim
I_SCHEME = 11      # turning scheme: 0 paper (Eq. 10 between RK4 steps), 1 continuous
I_HASWIN = 12
I_MAXSTEPS = 13
I_NUSER = 14       # number of events from the file (the rest are implied defaults)
I_NG = 16

# ---- I: per stage (base = I_NG + k * IS)
SI_MOTOR = 0
SI_THRUST = 1      # T offset, -1 for constant thrust
SI_VAC = 2
SI_MASSMODE = 3    # 0 impulse-proportional, 1 isp, 2 propellant table
SI_PROPTAB = 4
SI_AERO = 5
SI_CD = 6
SI_CDKIND = 7      # 0 none, 1 mach, 2 alpha, 3 mach x alpha
SI_CL = 8
SI_CLKIND = 9
SI_CDP = 10
SI_CDPKIND = 11
IS = 12

# ---- I: per event (base = I_NG + NS*IS + e * IE), per action (after the events)
EI_KIND = 0
EI_STAGE = 1
EI_A0 = 2
EI_NA = 3
IE = 4
AI_KIND = 0
AI_STAGE = 1
AI_DYN = 2
IA = 3

# ---- codes
C_TIME = 0
C_RAIL = 1
C_BURNOUT = 2
C_IGNITION = 3
C_APOGEE = 4
C_IMPACT = 5
C_ALT_BELOW = 6
C_ALT_ABOVE = 7
C_MACH_BELOW = 8
C_MACH_ABOVE = 9
C_Q_BELOW = 10
C_Q_ABOVE = 11
C_LIFTOFF = 12     # internal: the axial force on the rail first exceeds the axial weight
CONDITION_CODES = {"time": C_TIME, "rail_exit": C_RAIL, "burnout": C_BURNOUT,
                   "ignition": C_IGNITION, "apogee": C_APOGEE, "impact": C_IMPACT,
                   "altitude_below": C_ALT_BELOW, "altitude_above": C_ALT_ABOVE,
                   "mach_below": C_MACH_BELOW, "mach_above": C_MACH_ABOVE,
                   "dynamic_pressure_below": C_Q_BELOW, "dynamic_pressure_above": C_Q_ABOVE,
                   "liftoff": C_LIFTOFF}

A_IGNITE = 0
A_JETTISON = 1
A_DYNAMICS = 2
A_PITCH = 3
A_ELEV = 4
A_STOP = 5
A_FRAME = 6        # set the turning-manoeuvre frame (air | inertial | trim)
ACTION_CODES = {"ignite": A_IGNITE, "jettison": A_JETTISON, "dynamics": A_DYNAMICS,
                "pitch_rate_dps": A_PITCH, "elevation_deg": A_ELEV, "stop": A_STOP,
                "turning_frame": A_FRAME}

D_RAMP = 0
D_TURNING = 1
D_FREE = 2
D_PROGRAM = 3
DYNAMICS_CODES = {"ramp": D_RAMP, "turning": D_TURNING, "free": D_FREE, "program": D_PROGRAM}
DYNAMICS_NAMES = {v: k for k, v in DYNAMICS_CODES.items()}

FRAME_CODES = {"air": 0, "inertial": 1, "trim": 2}
SCHEME_CODES = {"paper": 0, "continuous": 1}

# ---- the mode vector M (per flight, changed by events), float64
M_DYN = 0
M_PITCH = 1        # rad/s of the axis angle theta (inertial, counter-clockwise)
M_BOTTOM = 2       # lowest attached stage
M_STOP = 3
M_HELD = 5         # 1 while the vehicle rests on the launcher (before lift-off)
M_FRAME = 6        # turning frame in force: 0 air, 1 inertial, 2 trim
M_TMID = 4         # mid-time of the current step (one-sided slopes of piecewise tables)
M_NG = 8
# then per stage: ignition time (NaN = not ignited), burn end time, burning flag for this step
M_IGN = 0
M_TEND = 1
M_BURN = 2
MS = 3

# ---- aux values filled by every right-hand-side evaluation
X_ALT = 0
X_MACH = 1
X_Q = 2
X_MASS = 3
X_THRUST = 4
X_DRAG = 5
X_LIFT = 6
X_ALPHA = 7
X_RHO = 8
X_PRES = 9
X_TEMP = 10
X_SOUND = 11
X_VR = 12          # radial velocity
X_VREL = 13        # air-relative speed
X_RAILS = 14       # distance along the rail from its base
X_FAX = 15         # specific non-gravitational force, body axes
X_FNO = 16
X_RELX = 18        # air-relative velocity components
X_RELY = 19
X_SDD = 17         # on the rail: axial acceleration along the rail if free to move
NX = 20

# ---- output columns of the time history
COLUMNS = (
    "time_s", "phase", "stage", "x_m", "y_m", "vx_mps", "vy_mps", "altitude_m", "downrange_m",
    "speed_inertial_mps", "speed_air_mps", "velocity_east_mps", "velocity_up_mps",
    "flight_path_angle_inertial_deg", "flight_path_angle_air_deg", "elevation_deg", "alpha_deg",
    "mach", "dynamic_pressure_Pa", "mass_kg", "thrust_N", "drag_N", "lift_N",
    "load_factor_axial", "load_factor_normal", "density_kgpm3", "pressure_Pa", "temperature_K",
    "speed_of_sound_mps", "theta_rad",
)
NCOL = len(COLUMNS)
(O_T, O_PHASE, O_STAGE, O_X, O_Y, O_VX, O_VY, O_ALT, O_DR, O_VI, O_VA, O_VE, O_VU, O_FPAI,
 O_FPAA, O_ELEV, O_ALPHA, O_MACH, O_Q, O_MASS, O_THRUST, O_DRAG, O_LIFT, O_NAX, O_NNO, O_RHO,
 O_PRES, O_TEMP, O_SOUND, O_THETA) = range(NCOL)

# ---- summary vector (NaN = does not occur)
(Y_APO_ALT, Y_APO_T, Y_APO_DR, Y_IMP_T, Y_IMP_DR,
 Y_QA_V, Y_QA_T, Y_QA_ALT, Y_QD_V, Y_QD_T, Y_QD_ALT,
 Y_MA_V, Y_MA_T, Y_MA_ALT, Y_MD_V, Y_MD_T, Y_MD_ALT,
 Y_F_T, Y_F_ALT, Y_F_DR, Y_F_VE, Y_F_VU, Y_F_MASS,
 Y_W_TOP, Y_W_BOT, Y_W_T0, Y_W_T1,
 Y_RAIL_T, Y_RAIL_V, Y_STEPS, Y_RHS, Y_FAIL_T, Y_FAIL_CODE, Y_FAIL_PHASE,
 Y_WARN, Y_W_MACH_AT) = range(36)
NY_G = 36
# then per stage burnout: time, altitude, air speed, Mach, downrange, mass
B_T = 0
B_ALT = 1
B_V = 2
B_MACH = 3
B_DR = 4
B_MASS = 5
BS = 6

# ---- status codes
ST_OK = 0
ST_RAIL = 1        # never leaves the rail
ST_NONFINITE = 2
ST_MASS = 3
ST_STEP = 4        # step size underflow
ST_MAXSTEPS = 5
ST_EMPTY = 6       # every stage jettisoned
STATUS_TEXT = {
    ST_RAIL: "the vehicle never leaves the rail (thrust never exceeds the axial weight, or burns out on the rail)",
    ST_NONFINITE: "the state became non-finite",
    ST_MASS: "the mass became zero or negative",
    ST_STEP: "the adaptive step cannot advance (step size underflow)",
    ST_MAXSTEPS: "the flight exceeded integrator.max_steps",
    ST_EMPTY: "every stage has been jettisoned: nothing is left to fly",
}
