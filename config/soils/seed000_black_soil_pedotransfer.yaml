# The seed 000 black-soil sandy loam with its strength from a pedotransfer function of matric
# suction, so that a soil-moisture reading (topic soil/moisture) moves Pc and the verdict live.
# Bekker/Mohr-Coulomb parameters and the concentration factor are seed 000 Table 1's (as in
# seed000_black_soil.yaml). ASSUMED, not in the paper: clay 15 % (a sandy loam), a wet soil at
# 3 kPa matric suction (shortly after rain; field capacity is about 10 kPa), Pc from Severiano
# et al. (2013), Pc = 129 h^0.15 kPa for clay <= 20 % (152 kPa at 3 kPa), uniform with depth,
# and the sandy-loam class average of the van Genuchten (1980) water retention curve (Carsel and
# Parrish 1988: theta_r 0.065, theta_s 0.41, alpha 7.5 1/m, so 1/alpha = 1.31 kPa, n 1.89) to
# read volumetric water content as suction.
name: black_soil_sandy_loam_pedotransfer
kc: "24.9 kN/m^(n+1)"
kphi: "3573 kN/m^(n+2)"
n: 1.09
cohesion: "2.5 kPa"
friction_angle: "28.2 deg"
shear_modulus_k: "0.041 m"
concentration_factor: 2
clay_fraction: 0.15
matric_suction: "3 kPa"
precompression:
  depths: ["0 m", "1.0 m"]
  pedotransfer: severiano_2013
water_retention:
  residual_water_content: 0.065
  saturated_water_content: 0.41
  air_entry: "1.31 kPa"
  n: 1.89
