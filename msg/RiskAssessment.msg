# Compaction risk under one running gear, or overall.

uint8 NO_RISK=0
uint8 RISK=1
uint8 HIGH_RISK=2
# No verdict could be given (reason says why): unknown, never to be taken as no risk.
uint8 NOT_ASSESSED=3

# Name of the running gear, or "overall".
string name

# NO_RISK, RISK, HIGH_RISK or NOT_ASSESSED.
uint8 level

# Depth at which stress is largest relative to soil strength (m, positive down).
float64 worst_depth

# Ratio of the vertical stress to the precompression stress at worst_depth (dimensionless).
float64 worst_ratio

# Vertical stress at worst_depth (Pa).
float64 worst_stress

# Human-readable reason, e.g. "sigma_z 182 kPa at 0.35 m is 1.21 x Pc (150 kPa): high risk".
string reason
